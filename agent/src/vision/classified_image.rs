//! The 8-bit class image of thesis §4.1 (the colour segmentation): each
//! pixel's set of colour classes, one bit a class, from the look-up table.
//! The stages classify lazily, only the pixels they scan ([`Classifier`]),
//! as the thesis' vision does through its scanlines; the whole image is
//! classified only when a viewer asks for it ([`ClassImage::classify`]).

use crate::vision::colour_table::{ClassSet, ColourClass, ColourTable};
use crate::vision::yuv_image::YuvImage;

/// An image seen through a colour table, classified pixel by pixel on demand.
#[derive(Clone, Copy, Debug)]
pub struct Classifier<'a> {
    pub image: &'a YuvImage,
    pub table: &'a ColourTable,
}

impl<'a> Classifier<'a> {
    pub fn new(image: &'a YuvImage, table: &'a ColourTable) -> Self {
        Self { image, table }
    }

    pub fn width(&self) -> u32 {
        self.image.width()
    }

    pub fn height(&self) -> u32 {
        self.image.height()
    }

    /// Pixel (`u`, `v`)'s Y, U and V.
    #[inline]
    pub fn yuv(&self, u: u32, v: u32) -> [u8; 3] {
        self.image.yuv(u, v)
    }

    /// Pixel (`u`, `v`)'s classes.
    #[inline]
    pub fn classes(&self, u: u32, v: u32) -> ClassSet {
        self.table.classify(self.image.yuv(u, v))
    }

    /// Whether pixel (`u`, `v`) has `class`.
    #[inline]
    pub fn is(&self, u: u32, v: u32, class: ColourClass) -> bool {
        self.classes(u, v).has(class)
    }
}

/// The whole class image, row by row from the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ClassImage {
    pub width: u32,
    pub height: u32,
    /// One [`ClassSet`] byte a pixel.
    pub classes: Vec<u8>,
}

impl ClassImage {
    /// Classifies every pixel (for the viewers; the stages do not need it).
    pub fn classify(image: &YuvImage, table: &ColourTable) -> Self {
        let cells = table.cells();
        let index =
            |y: u8, u: u8, v: u8| ((usize::from(y >> 2) << 12) | (usize::from(u >> 2) << 6)) | usize::from(v >> 2);
        let mut classes = Vec::with_capacity(image.width() as usize * image.height() as usize);
        for q in image.yuyv().chunks_exact(4) {
            classes.push(cells[index(q[0], q[1], q[3])]);
            classes.push(cells[index(q[2], q[1], q[3])]);
        }
        Self { width: image.width(), height: image.height(), classes }
    }

    /// Pixel (`u`, `v`)'s classes.
    pub fn get(&self, u: u32, v: u32) -> ClassSet {
        ClassSet(self.classes[v as usize * self.width as usize + u as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_whole_image_and_the_lazy_classifier_agree() {
        let mut img = YuvImage::filled(8, 2, [100, 90, 100]).unwrap();
        img.set_yuv(3, 1, [220, 128, 128]);
        let mut t = ColourTable::empty();
        t.paint([100, 90, 100], ColourClass::Field, 0, true);
        t.paint([220, 128, 128], ColourClass::Line, 0, true);
        let all = ClassImage::classify(&img, &t);
        let lazy = Classifier::new(&img, &t);
        for v in 0..2 {
            for u in 0..8 {
                assert_eq!(all.get(u, v), lazy.classes(u, v), "({u}, {v})");
            }
        }
        assert!(all.get(3, 1).has(ColourClass::Line));
        // Pixel 2 keeps its own Y but shares pixel 3's grey chroma: no class.
        assert_eq!(all.get(2, 1), ClassSet::EMPTY);
        assert!(all.get(2, 0).has(ColourClass::Field) && !all.get(3, 1).has(ColourClass::Field));
    }
}
