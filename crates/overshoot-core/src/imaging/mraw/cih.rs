//! Parsing of the CIH (text) and CIHX (XML) headers.

use super::super::error::{ImagingError, Result};
use std::collections::HashMap;
use std::path::Path;

/// On which side of a 16-bit word the significant bits sit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BitSide {
    Lower,
    Higher,
}

/// The facts of a header that the reader needs.
#[derive(Clone, Debug, PartialEq)]
pub struct CihHeader {
    pub fps: Option<f64>,
    pub width_px: u32,
    pub height_px: u32,
    /// Bits per stored pixel: 8, 12 or 16.
    pub color_bit: u8,
    /// Significant bits per pixel.
    pub effective_bit_depth: u8,
    pub effective_bit_side: BitSide,
    pub total_frames: usize,
    /// Number of the first saved frame relative to the trigger (can be < 0).
    pub start_frame: i64,
    pub camera: Option<String>,
    /// `MRaw` for raw recordings.
    pub file_format: Option<String>,
    /// `Mono` or `Color`.
    pub color_type: Option<String>,
}

/// Parse a text CIH header.
pub fn parse_cih_text(path: &Path, text: &str) -> Result<CihHeader> {
    let mut map: HashMap<String, (String, usize)> = HashMap::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim_end_matches('\r');
        if line.trim() == "END" {
            break;
        }
        if line.starts_with('#') {
            continue;
        }
        if let Some((k, v)) = line.split_once(':') {
            map.entry(k.trim().to_string())
                .or_insert_with(|| (v.trim().to_string(), n + 1));
        }
    }
    let get = |k: &str| map.get(k).map(|(v, l)| (v.as_str(), *l));
    build(path, &|k| get(text_key(k)))
}

/// Parse a CIHX header: binary preamble, then `<cih> ... </cih>`.
pub fn parse_cihx_bytes(path: &Path, bytes: &[u8]) -> Result<CihHeader> {
    let text = String::from_utf8_lossy(bytes);
    let start = text.find("<cih>").ok_or_else(|| ImagingError::Header {
        path: path.into(),
        line: None,
        message: "no `<cih>` element found".into(),
    })?;
    let end = text[start..]
        .find("</cih>")
        .map(|e| start + e + "</cih>".len())
        .ok_or_else(|| ImagingError::Header {
            path: path.into(),
            line: None,
            message: "`<cih>` element is not closed".into(),
        })?;
    let leaves = xml_leaves(&text[start..end]).map_err(|message| ImagingError::Header {
        path: path.into(),
        line: None,
        message,
    })?;
    let get = |k: &str| leaves.get(xml_key(k)).map(|v| (v.as_str(), 0usize));
    build(path, &|k| get(k))
}

/// Logical keys → CIH text keys.
fn text_key(k: &str) -> &str {
    match k {
        "fps" => "Record Rate(fps)",
        "width" => "Image Width",
        "height" => "Image Height",
        "color_bit" => "Color Bit",
        "eff_depth" => "EffectiveBit Depth",
        "eff_side" => "EffectiveBit Side",
        "total" => "Total Frame",
        "start" => "Start Frame",
        "camera" => "Camera Type",
        "format" => "File Format",
        "color_type" => "Color Type",
        other => other,
    }
}

/// Logical keys → CIHX element paths (below `cih`).
fn xml_key(k: &str) -> &str {
    match k {
        "fps" => "cih/recordInfo/recordRate",
        "width" => "cih/imageDataInfo/resolution/width",
        "height" => "cih/imageDataInfo/resolution/height",
        "color_bit" => "cih/imageDataInfo/colorInfo/bit",
        "eff_depth" => "cih/imageDataInfo/effectiveBit/depth",
        "eff_side" => "cih/imageDataInfo/effectiveBit/side",
        "total" => "cih/frameInfo/totalFrame",
        "start" => "cih/frameInfo/startFrame",
        "camera" => "cih/deviceInfo/deviceName",
        "format" => "cih/imageFileInfo/fileFormat",
        "color_type" => "cih/imageDataInfo/colorInfo/type",
        other => other,
    }
}

type Getter<'a> = dyn Fn(&str) -> Option<(&'a str, usize)> + 'a;

fn build<'a>(path: &Path, get: &Getter<'a>) -> Result<CihHeader> {
    let line_of = |l: usize| if l == 0 { None } else { Some(l) };
    let required = |k: &str| {
        get(k).ok_or_else(|| ImagingError::Header {
            path: path.into(),
            line: None,
            message: format!("missing key `{}`", text_key(k)),
        })
    };
    let int = |k: &str| -> Result<i64> {
        let (v, l) = required(k)?;
        v.trim().parse::<i64>().map_err(|_| ImagingError::Header {
            path: path.into(),
            line: line_of(l),
            message: format!("`{}` = `{v}` is not an integer", text_key(k)),
        })
    };
    let positive = |k: &str| -> Result<i64> {
        let v = int(k)?;
        if v <= 0 {
            return Err(ImagingError::Header {
                path: path.into(),
                line: get(k).and_then(|(_, l)| line_of(l)),
                message: format!("`{}` = {v} must be > 0", text_key(k)),
            });
        }
        Ok(v)
    };
    // Sizes are 32-bit in the frame types: a larger value is refused, not
    // wrapped (2^32 would become 0 and every frame 0 bytes long).
    let dimension = |k: &str| -> Result<u32> {
        let v = positive(k)?;
        u32::try_from(v).map_err(|_| ImagingError::Header {
            path: path.into(),
            line: get(k).and_then(|(_, l)| line_of(l)),
            message: format!(
                "`{}` = {v} is too large (at most {})",
                text_key(k),
                u32::MAX
            ),
        })
    };
    let width_px = dimension("width")?;
    let height_px = dimension("height")?;
    let color_bit = positive("color_bit")?;
    if ![8, 12, 16].contains(&color_bit) {
        return Err(ImagingError::Header {
            path: path.into(),
            line: get("color_bit").and_then(|(_, l)| line_of(l)),
            message: format!("`Color Bit` = {color_bit}: only 8, 12 and 16 are read"),
        });
    }
    let effective_bit_depth = match get("eff_depth") {
        Some(_) => positive("eff_depth")?,
        None => color_bit,
    };
    if effective_bit_depth > color_bit || effective_bit_depth < 8 {
        return Err(ImagingError::Header {
            path: path.into(),
            line: get("eff_depth").and_then(|(_, l)| line_of(l)),
            message: format!(
                "`EffectiveBit Depth` = {effective_bit_depth} must be in 8..={color_bit}"
            ),
        });
    }
    let effective_bit_side = match get("eff_side").map(|(v, l)| (v.to_ascii_lowercase(), l)) {
        None => BitSide::Lower,
        Some((v, _)) if v == "lower" => BitSide::Lower,
        Some((v, _)) if v == "higher" => BitSide::Higher,
        Some((v, l)) => {
            return Err(ImagingError::Header {
                path: path.into(),
                line: line_of(l),
                message: format!("`EffectiveBit Side` = `{v}` (expected Lower or Higher)"),
            });
        }
    };
    let total_frames = positive("total")? as usize;
    let start_frame = match get("start") {
        Some(_) => int("start")?,
        None => 0,
    };
    let fps = match get("fps") {
        None => None,
        Some((v, l)) => {
            let f: f64 = v.trim().parse().map_err(|_| ImagingError::Header {
                path: path.into(),
                line: line_of(l),
                message: format!("`Record Rate(fps)` = `{v}` is not a number"),
            })?;
            if !(f.is_finite() && f > 0.0) {
                return Err(ImagingError::Header {
                    path: path.into(),
                    line: line_of(l),
                    message: format!("`Record Rate(fps)` = {f} must be > 0"),
                });
            }
            Some(f)
        }
    };
    let color_type = get("color_type").map(|(v, _)| v.to_string());
    if let Some(ct) = &color_type
        && !ct.eq_ignore_ascii_case("mono")
    {
        return Err(ImagingError::Unsupported {
            path: path.into(),
            what: format!("`Color Type` = `{ct}` (only Mono recordings are read)"),
        });
    }
    Ok(CihHeader {
        fps,
        width_px,
        height_px,
        color_bit: color_bit as u8,
        effective_bit_depth: effective_bit_depth as u8,
        effective_bit_side,
        total_frames,
        start_frame,
        camera: get("camera").map(|(v, _)| v.to_string()),
        file_format: get("format").map(|(v, _)| v.to_string()),
        color_type,
    })
}

/// Text of every leaf element, keyed by its slash-joined path
/// (`cih/recordInfo/recordRate`); the first occurrence of a path wins.
/// A small reader for the well-formed, attribute-light XML of CIHX files.
fn xml_leaves(xml: &str) -> std::result::Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    let mut stack: Vec<String> = Vec::new();
    let mut text = String::new();
    let mut rest = xml;
    while let Some(lt) = rest.find('<') {
        text.push_str(&rest[..lt]);
        rest = &rest[lt..];
        if rest.starts_with("<!--") {
            let end = rest.find("-->").ok_or("unclosed comment")?;
            rest = &rest[end + 3..];
            continue;
        }
        let gt = rest.find('>').ok_or("unclosed tag")?;
        let tag = &rest[1..gt];
        rest = &rest[gt + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let name = name.trim();
            let open = stack
                .pop()
                .ok_or_else(|| format!("`</{name}>` closes nothing"))?;
            if open != name {
                return Err(format!("`</{name}>` closes `<{open}>`"));
            }
            let t = text.trim();
            if !t.is_empty() {
                let mut key = stack.join("/");
                if !key.is_empty() {
                    key.push('/');
                }
                key.push_str(name);
                out.entry(key).or_insert_with(|| xml_unescape(t));
            }
            text.clear();
        } else {
            let self_closing = tag.ends_with('/');
            let name = tag
                .trim_end_matches('/')
                .split_whitespace()
                .next()
                .ok_or("empty tag")?
                .to_string();
            text.clear();
            if !self_closing {
                stack.push(name);
            }
        }
    }
    if let Some(open) = stack.pop() {
        return Err(format!("`<{open}>` is not closed"));
    }
    Ok(out)
}

fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

#[cfg(test)]
mod tests {
    use super::*;

    const CIH: &str = "#Camera Information Header\nDate : 2016/4/21\nCamera Type : FASTCAM Mini UX50\nRecord Rate(fps) : 640\nTotal Frame : 12\nStart Frame : -20\nImage Width : 896\nImage Height : 368\nColor Type : Mono\nColor Bit : 16\nFile Format : MRaw\nEffectiveBit Depth : 12\nEffectiveBit Side : Lower\n\nEND\n";

    #[test]
    fn text_header_fields_are_read() {
        let h = parse_cih_text(Path::new("a.cih"), CIH).unwrap();
        assert_eq!(h.fps, Some(640.0));
        assert_eq!((h.width_px, h.height_px), (896, 368));
        assert_eq!((h.color_bit, h.effective_bit_depth), (16, 12));
        assert_eq!(h.effective_bit_side, BitSide::Lower);
        assert_eq!((h.total_frames, h.start_frame), (12, -20));
        assert_eq!(h.camera.as_deref(), Some("FASTCAM Mini UX50"));
    }

    #[test]
    fn bad_value_names_key_and_line() {
        let bad = CIH.replace("Image Width : 896", "Image Width : wide");
        let e = parse_cih_text(Path::new("a.cih"), &bad).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("Image Width") && msg.contains("line 7"),
            "{msg}"
        );
    }

    #[test]
    fn missing_key_is_named() {
        let bad = CIH.replace("Total Frame : 12\n", "");
        let msg = parse_cih_text(Path::new("a.cih"), &bad)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("Total Frame"), "{msg}");
    }

    #[test]
    fn xml_header_with_binary_preamble() {
        let mut bytes = vec![0u8, 1, 2, 0xFF, 0xFE];
        bytes.extend_from_slice(
            b"<cih><!-- c --><deviceInfo><deviceName>Mini UX50</deviceName></deviceInfo>\
            <recordInfo><recordRate>640</recordRate></recordInfo>\
            <frameInfo><totalFrame>5</totalFrame><startFrame>3</startFrame></frameInfo>\
            <imageDataInfo><resolution><width>64</width><height>32</height></resolution>\
            <colorInfo><type>Mono</type><bit>12</bit></colorInfo>\
            <effectiveBit><depth>12</depth><side>Lower</side></effectiveBit></imageDataInfo></cih>",
        );
        let h = parse_cihx_bytes(Path::new("a.cihx"), &bytes).unwrap();
        assert_eq!(h.fps, Some(640.0));
        assert_eq!((h.width_px, h.height_px, h.color_bit), (64, 32, 12));
        assert_eq!((h.total_frames, h.start_frame), (5, 3));
        assert_eq!(h.camera.as_deref(), Some("Mini UX50"));
    }

    #[test]
    fn mismatched_xml_is_refused() {
        let e = parse_cihx_bytes(Path::new("a.cihx"), b"<cih><a><b>1</a></b></cih>").unwrap_err();
        assert!(e.to_string().contains("closes"), "{e}");
    }
}
