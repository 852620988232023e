// Mesh view: flat-coloured triangles and their edges, in millimetres of the
// eye frame, mapped to the paint callback's viewport by one affine transform.

struct View {
    // ndc = position_mm * scale + offset
    scale: vec2<f32>,
    offset: vec2<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct VertexIn {
    @location(0) position_mm: vec2<f32>,
    // egui's convention: premultiplied, gamma-space colour.
    @location(1) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = vec4<f32>(v.position_mm * view.scale + view.offset, 0.0, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    return v.color;
}
