// File I/O: PFM, KITTI disparity PNG, and ordinary images through OpenCV.
//
// Every reader throws FileNotFound (missing file, message names the path),
// IoError (unreadable), or FormatError (malformed contents, message names the
// file and the problem). OpenCV is a private dependency: nothing here exposes it.
#pragma once

#include <cstdint>
#include <string>

#include "segstereo/errors.hpp"
#include "segstereo/image.hpp"

namespace segstereo {

// ---------------------------------------------------------------------------
// PFM (portable float map), Middlebury conventions.
//
// Header: magic "Pf" (1 channel) or "PF" (3 channels, interleaved RGB), width,
// height, scale, separated by whitespace ('#' comments to the end of a line
// are skipped between tokens); exactly one whitespace character (or "\r\n")
// ends the header. The sign of the scale gives the byte order of the samples
// (negative = little-endian, positive = big-endian); its magnitude is ignored.
// Rows are stored bottom to top. Every float (+inf, NaN) is kept bit for bit.
// ---------------------------------------------------------------------------

// Reads a PFM file into a 1-channel ("Pf") or 3-channel ("PF") image, row 0 at
// the top. The data size is checked against the file size before allocating,
// so a corrupt header cannot trigger a huge allocation. Extra bytes after the
// data are a FormatError too (they mean the header's size is wrong, or, when
// they are a line of text after the scale line, a comment there, which PFM
// does not allow; the message says which).
Image<float> ReadPfm(const std::string& path);

// Writers (WritePfm, WriteKittiDisparity, WriteImage, and calib.hpp's
// WriteMiddleburyCalib) write the whole file to a temporary file in the
// target's directory and rename it over the target: if writing fails (full
// disk, missing directory, the target is a directory), IoError names the
// path and the reason, an existing target is left as it was and no
// temporary file remains. A target that is a device or pipe is written
// directly; through a symbolic link, the file it points to is replaced.

// Writes a float32 image with 1 or 3 channels (any row stride) as "Pf"/"PF",
// little-endian (scale -1), rows bottom to top. Throws TypeMismatch for other
// types or channel counts, InvalidArgument for an empty image, IoError when
// the file cannot be written.
void WritePfm(const std::string& path, const ImageView& image);

// ---------------------------------------------------------------------------
// KITTI disparity PNG: 16-bit grey, disparity = value / 256, 0 = invalid.
// ---------------------------------------------------------------------------

// Reads a KITTI disparity PNG: d = value / 256 exactly, value 0 -> +inf.
// Throws FormatError if the file is not a 1-channel 16-bit image.
DisparityImage ReadKittiDisparity(const std::string& path);

// Writes a float32 1-channel disparity as a KITTI PNG. Non-finite +inf (the
// invalid marker) is written as 0. Finite values are rounded to the nearest
// 1/256 (half away from zero): value = lround(d * 256). A finite d so small
// that it rounds to 0 (0 <= d < 1/512) is written as 1 (= 1/256 px) so that a
// valid pixel never turns into "invalid"; the error is at most 1/256 px.
// Throws InvalidArgument naming the first offending pixel for a negative d, a
// NaN or -inf, or a d that does not fit (value > 65535, i.e. d >= 65535.5/256,
// which includes every d >= 256).
void WriteKittiDisparity(const std::string& path, const ImageView& disparity);

// ---------------------------------------------------------------------------
// Ordinary images (PNG, PPM/PGM, JPEG, ... whatever OpenCV decodes).
// ---------------------------------------------------------------------------

enum class ReadMode : std::uint8_t {
  kUnchanged,  // as stored: grey stays 1 channel, colour becomes RGB (alpha dropped),
               // palette images become RGB of their palette colours
  kGrey,       // 1 channel: colour (and palette colours) converted to luminance
  kColour,     // 3 channels RGB: grey replicated
};

// "unchanged" / "grey" (or "gray") / "colour" (or "color") -> ReadMode.
// Throws InvalidArgument naming the allowed values otherwise.
ReadMode ParseReadMode(const std::string& name);

// An image of either stored depth, as read from a file.
struct LoadedImage {
  PixelType type = PixelType::kU8;  // kU8 or kU16: which member holds the pixels
  Image<std::uint8_t> u8;           // the pixels when type == kU8 (else empty)
  Image<std::uint16_t> u16;         // the pixels when type == kU16 (else empty)

  ImageView view() const { return type == PixelType::kU16 ? u16.view() : u8.view(); }
  int width() const { return view().width; }
  int height() const { return view().height; }
  int channels() const { return view().channels; }
};

// Reads an image with OpenCV and returns it in RGB order with the stored depth
// (8 or 16 bit) and 1 or 3 channels (alpha always dropped; EXIF orientation is
// ignored so pixels are as stored). Palette PNGs are expanded to their palette
// colours, so in kGrey mode a black/white palette mask reads as 0/255 (not as
// the palette index 0/1). Throws FileNotFound, FormatError (not decodable, or
// a float/32-bit image).
LoadedImage ReadImage(const std::string& path, ReadMode mode = ReadMode::kUnchanged);

// Writes a uint8 or uint16 image (any row stride) given in RGB(A) order.
// The extension picks the format: .png (1, 3 or 4 channels), .ppm (3),
// .pgm (1); 8 or 16 bit each. Throws InvalidArgument for another extension or
// an empty image, TypeMismatch for a type/channel count the format cannot hold,
// IoError when writing fails.
void WriteImage(const std::string& path, const ImageView& image);

}  // namespace segstereo
