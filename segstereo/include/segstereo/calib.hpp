// Stereo calibration files: Middlebury calib.txt and KITTI projection matrices,
// and the disparity -> depth relation Z = baseline * f / (d + doffs).
//
// Readers throw FileNotFound for a missing file and FormatError naming the
// file and the key for a missing required key, an unparseable number or a
// matrix of the wrong shape.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "segstereo/errors.hpp"
#include "segstereo/image.hpp"

namespace segstereo {

// Middlebury 2014 calib.txt ("key=value" lines; matrices as "[a b c; d e f; g h i]").
struct MiddleburyCalib {
  Eigen::Matrix3d cam0 = Eigen::Matrix3d::Identity();  // left intrinsics [f 0 cx; 0 f cy; 0 0 1], pixels
  Eigen::Matrix3d cam1 = Eigen::Matrix3d::Identity();  // right intrinsics, pixels
  double doffs = 0.0;     // x-difference of the principal points, cx1 - cx0 [px]
  double baseline = 0.0;  // camera baseline [mm]
  int width = 0;          // image width [px], >= 1
  int height = 0;         // image height [px], >= 1
  int ndisp = 0;          // a conservative bound on the disparity range an algorithm may use [px], >= 1
  // Optional keys (absent in some files):
  std::optional<int> isint;     // 1 if the ground truth has integer disparities only, else 0
  std::optional<double> vmin;   // lower disparity bound for visualisation only (algorithms must not use it) [px]
  std::optional<double> vmax;   // upper disparity bound for visualisation only [px]
  std::optional<double> dyavg;  // average residual vertical disparity [px]
  std::optional<double> dymax;  // maximum residual vertical disparity [px]
  // Keys this struct does not know, in file order (key, value text), so that a
  // read-write round trip keeps them.
  std::vector<std::pair<std::string, std::string>> extra;

  double focal() const { return cam0(0, 0); }  // f of the left camera [px]
  // Throws InvalidArgument naming the field unless sizes and ndisp are >= 1
  // and every number is finite, and naming the extra key unless every extra
  // key and value reads back as it is: a key non-empty, without '=', line
  // breaks or leading/trailing whitespace, not starting with '#', not one of
  // the keys above and not given twice; a value without line breaks or
  // leading/trailing whitespace.
  void Check() const;
};

// Parses calib.txt text; `source` names the file in error messages.
MiddleburyCalib ParseMiddleburyCalib(const std::string& text, const std::string& source);
// Reads a calib.txt. Required keys: cam0, cam1, doffs, baseline, width, height, ndisp.
MiddleburyCalib ReadMiddleburyCalib(const std::string& path);
// Writes a calib.txt in Middlebury's layout (numbers in shortest round-trip
// form, optional keys only when set, then the extra keys). Calls Check() first.
void WriteMiddleburyCalib(const std::string& path, const MiddleburyCalib& calib);

using ProjectionMatrix = Eigen::Matrix<double, 3, 4>;

// KITTI calib.txt (stereo 2012 layout: "P0: p00 p01 ... p23", 12 numbers per
// line, row-major; the 2015 names "P_rect_00:".."P_rect_03:" are accepted for
// P0..P3). P0/P1 are the rectified grey cameras (image_0/image_1), P2/P3 the
// colour cameras (image_2/image_3). Other keys (R0_rect, Tr_velo_to_cam, ...)
// are ignored.
struct KittiCalib {
  std::array<std::optional<ProjectionMatrix>, 4> P;  // P0..P3; P0 and P1 always present after reading

  // Focal length of camera i [px]: P_i(0, 0). Throws InvalidArgument if P_i is absent.
  double Focal(int i = 0) const;
  // Baseline between cameras `left` and `right` [m]: each P_i = K [I | t_i] with
  // P_i(0, 3) = f * t_i.x, so baseline = t_left.x - t_right.x
  // = P_left(0,3)/P_left(0,0) - P_right(0,3)/P_right(0,0). Positive for a normal rig.
  double Baseline(int left = 0, int right = 1) const;
};

KittiCalib ParseKittiCalib(const std::string& text, const std::string& source);
// Reads a KITTI calib.txt. Required keys: P0 and P1.
KittiCalib ReadKittiCalib(const std::string& path);

// Depth from disparity: Z = baseline * focal / (d + doffs), in the baseline's
// unit (mm for Middlebury, m for KITTI where doffs = 0). Returns +inf
// ("unknown") when d is not finite or d + doffs <= 0 (no point in front of the rig).
double DepthFromDisparity(double disparity, double baseline, double focal, double doffs);
// The same for a float32 1-channel disparity image (any stride); output float32.
// Throws TypeMismatch for another type, InvalidArgument for an empty image or
// a non-finite or non-positive baseline/focal.
Image<float> DisparityToDepth(const ImageView& disparity, double baseline, double focal, double doffs);

}  // namespace segstereo
