//! A camera frame as the NAO grabs it: YUV 4:2:2, packed as YUYV (two
//! pixels share one U and one V: `Y0 U Y1 V`). The thesis' vision reads
//! this format directly (§3.2.2.3); RGB files from other tools are converted
//! with the full-range BT.601 matrix (JFIF's, which the NAO's cameras use).

use serde::Serialize;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum YuvImageError {
    #[error("a YUV 4:2:2 image needs an even, non-zero width and a non-zero height, not {width} × {height}")]
    BadSize { width: u32, height: u32 },
    #[error("a {width} × {height} YUV 4:2:2 image has {expected} bytes, not {actual}")]
    WrongLength { width: u32, height: u32, expected: usize, actual: usize },
}

/// One YUYV frame, rows from the top.
#[derive(Clone, PartialEq, Eq, Serialize)]
pub struct YuvImage {
    width: u32,
    height: u32,
    #[serde(skip)]
    data: Vec<u8>,
}

impl std::fmt::Debug for YuvImage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "YuvImage({} × {})", self.width, self.height)
    }
}

/// Full-range BT.601 (JFIF): RGB to YUV, each 0–255, chroma centred on 128.
pub fn rgb_to_yuv([r, g, b]: [u8; 3]) -> [u8; 3] {
    let (r, g, b) = (f32::from(r), f32::from(g), f32::from(b));
    let y = 0.299 * r + 0.587 * g + 0.114 * b;
    let u = 128.0 - 0.168_736 * r - 0.331_264 * g + 0.5 * b;
    let v = 128.0 + 0.5 * r - 0.418_688 * g - 0.081_312 * b;
    [y, u, v].map(|c| c.round().clamp(0.0, 255.0) as u8)
}

/// The inverse of [`rgb_to_yuv`].
pub fn yuv_to_rgb([y, u, v]: [u8; 3]) -> [u8; 3] {
    let (y, u, v) = (f32::from(y), f32::from(u) - 128.0, f32::from(v) - 128.0);
    let r = y + 1.402 * v;
    let g = y - 0.344_136 * u - 0.714_136 * v;
    let b = y + 1.772 * u;
    [r, g, b].map(|c| c.round().clamp(0.0, 255.0) as u8)
}

fn check_size(width: u32, height: u32) -> Result<usize, YuvImageError> {
    if width == 0 || height == 0 || !width.is_multiple_of(2) {
        return Err(YuvImageError::BadSize { width, height });
    }
    Ok(width as usize * height as usize * 2)
}

impl YuvImage {
    /// Wraps YUYV bytes: `width × height × 2` of them.
    pub fn from_yuyv(width: u32, height: u32, data: Vec<u8>) -> Result<Self, YuvImageError> {
        let expected = check_size(width, height)?;
        if data.len() != expected {
            return Err(YuvImageError::WrongLength { width, height, expected, actual: data.len() });
        }
        Ok(Self { width, height, data })
    }

    /// A frame of one colour (Y, U, V).
    pub fn filled(width: u32, height: u32, yuv: [u8; 3]) -> Result<Self, YuvImageError> {
        let n = check_size(width, height)?;
        let data = [yuv[0], yuv[1], yuv[0], yuv[2]].iter().copied().cycle().take(n).collect();
        Ok(Self { width, height, data })
    }

    /// Converts packed RGB (`width × height × 3` bytes); each pixel pair's
    /// chroma is the mean of the two, as a 4:2:2 sensor samples it.
    pub fn from_rgb(width: u32, height: u32, rgb: &[u8]) -> Result<Self, YuvImageError> {
        let n = check_size(width, height)?;
        let expected = width as usize * height as usize * 3;
        if rgb.len() != expected {
            return Err(YuvImageError::WrongLength { width, height, expected, actual: rgb.len() });
        }
        let mut data = Vec::with_capacity(n);
        for pair in rgb.chunks_exact(6) {
            let a = rgb_to_yuv([pair[0], pair[1], pair[2]]);
            let b = rgb_to_yuv([pair[3], pair[4], pair[5]]);
            let mean = |i: usize| (u16::from(a[i]) + u16::from(b[i])).div_ceil(2) as u8;
            data.extend([a[0], mean(1), b[0], mean(2)]);
        }
        Ok(Self { width, height, data })
    }

    /// Packed RGB, `width × height × 3` bytes.
    pub fn to_rgb(&self) -> Vec<u8> {
        let mut rgb = Vec::with_capacity(self.width as usize * self.height as usize * 3);
        for q in self.data.chunks_exact(4) {
            rgb.extend(yuv_to_rgb([q[0], q[1], q[3]]));
            rgb.extend(yuv_to_rgb([q[2], q[1], q[3]]));
        }
        rgb
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The YUYV bytes.
    pub fn yuyv(&self) -> &[u8] {
        &self.data
    }

    /// Mutable YUYV bytes, for renderers that write in place.
    pub fn yuyv_mut(&mut self) -> &mut [u8] {
        &mut self.data
    }

    /// Pixel (`u`, `v`)'s own Y with its pair's U and V. Panics outside the image.
    #[inline]
    pub fn yuv(&self, u: u32, v: u32) -> [u8; 3] {
        assert!(u < self.width && v < self.height, "pixel ({u}, {v}) outside {self:?}");
        let pair = (v as usize * self.width as usize + (u as usize & !1)) * 2;
        [self.data[pair + (u as usize & 1) * 2], self.data[pair + 1], self.data[pair + 3]]
    }

    /// Sets pixel (`u`, `v`)'s Y and its pair's U and V.
    #[inline]
    pub fn set_yuv(&mut self, u: u32, v: u32, [y, cu, cv]: [u8; 3]) {
        assert!(u < self.width && v < self.height, "pixel ({u}, {v}) outside {self:?}");
        let pair = (v as usize * self.width as usize + (u as usize & !1)) * 2;
        self.data[pair + (u as usize & 1) * 2] = y;
        self.data[pair + 1] = cu;
        self.data[pair + 3] = cv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgb_round_trips_within_the_chroma_sharing() {
        let rgb: Vec<u8> = [[200, 30, 40], [200, 30, 40], [20, 160, 40], [20, 160, 40]].concat();
        let img = YuvImage::from_rgb(4, 1, &rgb).unwrap();
        assert_eq!(img.yuyv().len(), 8);
        let back = img.to_rgb();
        for (a, b) in rgb.iter().zip(&back) {
            assert!(a.abs_diff(*b) <= 2, "{rgb:?} → {back:?}");
        }
        // Grey has no chroma.
        assert_eq!(rgb_to_yuv([128, 128, 128]), [128, 128, 128]);
        let green = img.yuv(3, 0);
        assert!(green[1] < 128 && green[2] < 128, "green has U and V below the centre: {green:?}");
    }

    #[test]
    fn pixels_share_chroma_in_pairs_and_sizes_are_checked() {
        let mut img = YuvImage::filled(4, 2, [16, 128, 128]).unwrap();
        img.set_yuv(1, 1, [235, 90, 200]);
        assert_eq!(img.yuv(1, 1), [235, 90, 200]);
        assert_eq!(img.yuv(0, 1), [16, 90, 200]);
        assert_eq!(img.yuv(2, 1), [16, 128, 128]);
        assert!(matches!(YuvImage::filled(3, 2, [0; 3]), Err(YuvImageError::BadSize { .. })));
        assert!(matches!(YuvImage::from_yuyv(2, 2, vec![0; 7]), Err(YuvImageError::WrongLength { .. })));
    }
}
