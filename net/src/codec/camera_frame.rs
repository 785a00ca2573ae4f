//! A humanoid's camera images on request, for the calibration panel against
//! a robot process (thesis §6.2.2: "a live feed from a NAO robot's
//! camera"): the station's signed [`CameraRequest`] (kind 16) names the
//! camera and the UDP port to answer to; the body grabs one image, and it
//! comes back as a PNG in [`CameraChunk`]s (kind 17), each with the head's
//! joints and the IMU at capture, so that the panel draws its overlay from
//! the pose the image was taken in. Chunks travel from the body to its agent
//! on the RTDB and from the agent to the asking port, never to the team port.
//!
//! ```text
//! Request  robot u8 · camera u8 · request u32 · reply port u16
//! Chunk    robot u8 · camera u8 · request u32 · capture time f64 · neck yaw, pitch f32 ·
//!          roll, pitch f32 · index u8 · count u8 · length u16 · bytes
//! ```

use super::frame::{DecodeError, HEADER_LEN, Kind, MAX_DATAGRAM};
use super::wire::{F32, F64, Reader, U8, U16, U32, Writer};
use std::collections::BTreeMap;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::worldstate::RobotId;

/// Image bytes in one chunk.
pub const MAX_CHUNK_BYTES: usize = 1200;
/// Chunks in one image (the wire's count is one byte): an image file of at most 306,000 bytes.
pub const MAX_CHUNKS: usize = 255;
const CHUNK_FIXED_LEN: usize = 2 * U8 + U32 + F64 + 4 * F32 + 2 * U8 + U16;
const _: () = assert!(HEADER_LEN + CHUNK_FIXED_LEN + MAX_CHUNK_BYTES <= MAX_DATAGRAM);
const _: () = assert!(MAX_CHUNKS <= u8::MAX as usize);

/// The station asks robot `robot` for one image of `camera`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CameraRequest {
    pub robot: RobotId,
    pub camera: CameraId,
    /// Rises with each request; the robot answers each once.
    pub request: u32,
    /// The asker's UDP port on the address the request came from.
    pub reply_port: u16,
}

/// One piece of a PNG image.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraChunk {
    pub robot: RobotId,
    pub camera: CameraId,
    pub request: u32,
    /// Body time of the capture, s.
    pub capture_time: f64,
    /// HeadYaw and HeadPitch at capture, rad.
    pub neck: [f64; 2],
    pub imu: ImuAngles,
    pub index: u8,
    pub count: u8,
    pub bytes: Vec<u8>,
}

/// A whole image, as the station holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraImageMessage {
    pub robot: RobotId,
    pub camera: CameraId,
    pub request: u32,
    pub capture_time: f64,
    pub neck: [f64; 2],
    pub imu: ImuAngles,
    /// The image file: PNG or JPEG.
    pub png: Vec<u8>,
}

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("an image of {bytes} bytes needs more than {MAX_CHUNKS} chunks of {MAX_CHUNK_BYTES} bytes")]
pub struct ImageTooLarge {
    pub bytes: usize,
}

/// A camera's code on the wire and in the log: 0 top, 1 bottom.
pub fn camera_code(c: CameraId) -> u8 {
    match c {
        CameraId::Top => 0,
        CameraId::Bottom => 1,
    }
}

pub fn camera_from_code(c: u8) -> Option<CameraId> {
    match c {
        0 => Some(CameraId::Top),
        1 => Some(CameraId::Bottom),
        _ => None,
    }
}

pub fn encode_camera_request(r: &CameraRequest, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::CameraRequest, sent_unix_us);
    w.u8(r.robot);
    w.u8(camera_code(r.camera));
    w.u32(r.request);
    w.u16(r.reply_port);
    w.finish()
}

pub(super) fn read_camera_request(r: &mut Reader<'_>) -> Result<CameraRequest, DecodeError> {
    let robot = r.u8("robot")?;
    let camera = camera_from_code(r.u8("camera")?).ok_or(DecodeError::InvalidField("camera"))?;
    let request = r.u32("request")?;
    let reply_port = r.u16("reply port")?;
    if reply_port == 0 {
        return Err(DecodeError::InvalidField("reply port"));
    }
    Ok(CameraRequest { robot, camera, request, reply_port })
}

pub fn encode_camera_chunk(c: &CameraChunk, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::CameraChunk, sent_unix_us);
    w.u8(c.robot);
    w.u8(camera_code(c.camera));
    w.u32(c.request);
    w.f64(c.capture_time);
    w.f32(c.neck[0]);
    w.f32(c.neck[1]);
    w.f32(c.imu.roll);
    w.f32(c.imu.pitch);
    w.u8(c.index);
    w.u8(c.count);
    let bytes = &c.bytes[..c.bytes.len().min(MAX_CHUNK_BYTES)];
    w.u16(u16::try_from(bytes.len()).unwrap_or(u16::MAX));
    w.bytes(bytes);
    w.finish()
}

pub(super) fn read_camera_chunk(r: &mut Reader<'_>) -> Result<CameraChunk, DecodeError> {
    let robot = r.u8("robot")?;
    let camera = camera_from_code(r.u8("camera")?).ok_or(DecodeError::InvalidField("camera"))?;
    let request = r.u32("request")?;
    let capture_time = r.f64("capture time")?;
    let neck = [r.f32("neck")?, r.f32("neck")?];
    let imu = ImuAngles { roll: r.f32("imu")?, pitch: r.f32("imu")? };
    let index = r.u8("index")?;
    let count = r.u8("count")?;
    if count == 0 || usize::from(count) > MAX_CHUNKS || index >= count {
        return Err(DecodeError::InvalidField("chunk index"));
    }
    let len = usize::from(r.u16("length")?);
    if len > MAX_CHUNK_BYTES {
        return Err(DecodeError::TooMany { field: "chunk bytes", count: len, max: MAX_CHUNK_BYTES });
    }
    let bytes = r.bytes("chunk bytes", len)?;
    Ok(CameraChunk { robot, camera, request, capture_time, neck, imu, index, count, bytes })
}

/// `image`'s PNG in chunks.
pub fn chunk_image(image: &CameraImageMessage) -> Result<Vec<CameraChunk>, ImageTooLarge> {
    let pieces: Vec<&[u8]> = image.png.chunks(MAX_CHUNK_BYTES).collect();
    if pieces.is_empty() || pieces.len() > MAX_CHUNKS {
        return Err(ImageTooLarge { bytes: image.png.len() });
    }
    let count = pieces.len() as u8;
    Ok(pieces
        .into_iter()
        .enumerate()
        .map(|(i, bytes)| CameraChunk {
            robot: image.robot,
            camera: image.camera,
            request: image.request,
            capture_time: image.capture_time,
            neck: image.neck,
            imu: image.imu,
            index: i as u8,
            count,
            bytes: bytes.to_vec(),
        })
        .collect())
}

/// Puts images together from their chunks, in any order; an image whose
/// chunks stop coming is dropped when a newer request of its robot completes.
#[derive(Clone, Debug, Default)]
pub struct ImageAssembler {
    partial: BTreeMap<(RobotId, u32), Vec<Option<CameraChunk>>>,
}

impl ImageAssembler {
    /// Takes a chunk; the image when it was the last one missing.
    pub fn push(&mut self, chunk: CameraChunk) -> Option<CameraImageMessage> {
        let key = (chunk.robot, chunk.request);
        let slots = self.partial.entry(key).or_insert_with(|| vec![None; usize::from(chunk.count)]);
        if slots.len() != usize::from(chunk.count) {
            return None; // a chunk that disagrees with its image's count
        }
        let i = usize::from(chunk.index);
        slots[i] = Some(chunk);
        if slots.iter().any(Option::is_none) {
            return None;
        }
        let chunks: Vec<CameraChunk> = self.partial.remove(&key)?.into_iter().flatten().collect();
        // Older requests of this robot will not complete any more.
        self.partial.retain(|(robot, request), _| *robot != key.0 || *request > key.1);
        let first = chunks.first()?;
        Some(CameraImageMessage {
            robot: first.robot,
            camera: first.camera,
            request: first.request,
            capture_time: first.capture_time,
            neck: first.neck,
            imu: first.imu,
            png: chunks.iter().flat_map(|c| c.bytes.iter().copied()).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::{Body, decode};

    fn image(len: usize) -> CameraImageMessage {
        CameraImageMessage {
            robot: 3,
            camera: CameraId::Bottom,
            request: 9,
            capture_time: 12.5,
            neck: [0.25, -0.5],
            imu: ImuAngles { roll: 0.0625, pitch: -0.125 },
            png: (0..len).map(|i| (i % 251) as u8).collect(),
        }
    }

    #[test]
    fn an_image_crosses_in_chunks_in_any_order_and_a_request_round_trips() {
        let img = image(5 * MAX_CHUNK_BYTES + 17);
        let mut chunks = chunk_image(&img).unwrap();
        assert_eq!(chunks.len(), 6);
        chunks.reverse();
        let mut a = ImageAssembler::default();
        let mut got = None;
        for c in chunks {
            let bytes = encode_camera_chunk(&c, 1);
            assert!(bytes.len() <= MAX_DATAGRAM);
            let Body::CameraChunk(back) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
            assert!(got.is_none(), "complete only with the last chunk");
            got = a.push(back);
        }
        assert_eq!(got.unwrap(), img);
        let req = CameraRequest { robot: 2, camera: CameraId::Top, request: 4, reply_port: 5000 };
        assert_eq!(decode(&encode_camera_request(&req, 0)).unwrap().body, Body::CameraRequest(req));
    }

    #[test]
    fn too_large_images_and_bad_chunks_are_refused() {
        assert!(chunk_image(&image(MAX_CHUNKS * MAX_CHUNK_BYTES + 1)).is_err());
        assert!(chunk_image(&image(0)).is_err());
        let mut c = chunk_image(&image(10)).unwrap().remove(0);
        c.index = 1; // of one
        assert!(decode(&encode_camera_chunk(&c, 0)).is_err());
        let req = CameraRequest { robot: 2, camera: CameraId::Top, request: 4, reply_port: 0 };
        assert!(decode(&encode_camera_request(&req, 0)).is_err());
        // A newer image completing drops an older one left unfinished.
        let mut a = ImageAssembler::default();
        let old = chunk_image(&image(3 * MAX_CHUNK_BYTES)).unwrap();
        assert!(a.push(old[0].clone()).is_none());
        let mut newer = image(10);
        newer.request = 10;
        assert!(a.push(chunk_image(&newer).unwrap().remove(0)).is_some());
        assert!(a.partial.is_empty());
    }
}
