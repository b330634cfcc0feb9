#include "segstereo/calib.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "io_util.hpp"

namespace segstereo {

namespace {

// Calibration files are a few hundred bytes; anything this large is not one.
constexpr std::uint64_t kMaxCalibBytes = 1 << 20;

// The keys MiddleburyCalib has fields for; every other key is an extra.
const std::set<std::string>& KnownCalibKeys() {
  static const std::set<std::string> known = {"cam0", "cam1", "doffs", "baseline", "width", "height",
                                              "ndisp", "isint", "vmin", "vmax", "dyavg", "dymax"};
  return known;
}

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n\v\f";
  const std::size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

std::vector<std::string> SplitWhitespace(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) out.push_back(tok);
  return out;
}

// Whole-token finite double, else FormatError naming source and key.
double ParseNumber(const std::string& token, const std::string& source, const std::string& key) {
  const std::string t = Trim(token);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size())
    throw FormatError("'" + source + "': key '" + key + "': '" + t + "' is not a number");
  if (!std::isfinite(v)) throw FormatError("'" + source + "': key '" + key + "': '" + t + "' is not finite");
  return v;
}

int ParseInt(const std::string& token, const std::string& source, const std::string& key) {
  const double v = ParseNumber(token, source, key);
  if (v != std::floor(v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw FormatError("'" + source + "': key '" + key + "': '" + Trim(token) + "' is not a whole number");
  return static_cast<int>(v);
}

Eigen::Matrix3d ParseMatrix3(const std::string& value, const std::string& source, const std::string& key) {
  const std::string v = Trim(value);
  const std::string shape_hint = "; expected a 3x3 matrix written [a b c; d e f; g h i]";
  if (v.size() < 2 || v.front() != '[' || v.back() != ']')
    throw FormatError("'" + source + "': key '" + key + "': '" + v + "' is not in brackets" + shape_hint);
  std::vector<std::string> rows;
  std::string inner = v.substr(1, v.size() - 2), row;
  std::istringstream in(inner);
  while (std::getline(in, row, ';')) rows.push_back(row);
  if (rows.size() != 3)
    throw FormatError("'" + source + "': key '" + key + "': has " + std::to_string(rows.size()) + " rows" +
                      shape_hint);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const std::vector<std::string> nums = SplitWhitespace(rows[r]);
    if (nums.size() != 3)
      throw FormatError("'" + source + "': key '" + key + "': row " + std::to_string(r + 1) + " has " +
                        std::to_string(nums.size()) + " numbers" + shape_hint);
    for (int c = 0; c < 3; ++c) m(r, c) = ParseNumber(nums[c], source, key);
  }
  return m;
}

// Shortest text that reads back as the same double.
std::string FormatNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string FormatMatrix3(const Eigen::Matrix3d& m) {
  std::string s = "[";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s += FormatNumber(m(r, c)) + (c < 2 ? " " : "");
    s += r < 2 ? "; " : "]";
  }
  return s;
}

std::string TextOf(const std::vector<char>& bytes) { return std::string(bytes.begin(), bytes.end()); }

}  // namespace

void MiddleburyCalib::Check() const {
  auto finite = [](const char* name, double v) {
    if (!std::isfinite(v)) throw InvalidArgument(std::string("MiddleburyCalib: ") + name + " must be finite");
  };
  if (!cam0.allFinite()) throw InvalidArgument("MiddleburyCalib: cam0 must be finite");
  if (!cam1.allFinite()) throw InvalidArgument("MiddleburyCalib: cam1 must be finite");
  finite("doffs", doffs);
  finite("baseline", baseline);
  // Depth is baseline * f / (d + doffs): a zero or negative baseline is a
  // broken file, not a camera.
  if (!(baseline > 0))
    throw InvalidArgument("MiddleburyCalib: baseline must be > 0 (mm), got " + std::to_string(baseline));
  if (width < 1) throw InvalidArgument("MiddleburyCalib: width must be >= 1, got " + std::to_string(width));
  if (height < 1) throw InvalidArgument("MiddleburyCalib: height must be >= 1, got " + std::to_string(height));
  if (ndisp < 1) throw InvalidArgument("MiddleburyCalib: ndisp must be >= 1, got " + std::to_string(ndisp));
  if (isint && *isint != 0 && *isint != 1)
    throw InvalidArgument("MiddleburyCalib: isint must be 0 or 1, got " + std::to_string(*isint));
  if (vmin) finite("vmin", *vmin);
  if (vmax) finite("vmax", *vmax);
  if (dyavg) finite("dyavg", *dyavg);
  if (dymax) finite("dymax", *dymax);
  if (vmin && vmax && *vmin > *vmax)
    throw InvalidArgument("MiddleburyCalib: vmin (" + std::to_string(*vmin) + ") must be <= vmax (" +
                          std::to_string(*vmax) + ")");
  // Extra keys must read back as they are (ParseMiddleburyCalib): the reader
  // trims keys and values, skips lines starting with '#' and refuses a key
  // seen twice.
  std::set<std::string> seen;
  for (const auto& [k, v] : extra) {
    const std::string where = "MiddleburyCalib: extra key '" + k + "'";
    if (Trim(k).empty()) throw InvalidArgument(where + " is empty (or only whitespace); a key must have a name");
    if (k.find_first_of("=\n\r") != std::string::npos)
      throw InvalidArgument(where + " contains '=' or a line break; allowed: neither");
    if (Trim(k) != k)
      throw InvalidArgument(where + " has leading or trailing whitespace, which reading drops; allowed: none");
    if (k[0] == '#') throw InvalidArgument(where + " starts with '#', so the line would read back as a comment");
    if (KnownCalibKeys().count(k))
      throw InvalidArgument(where + " is a key with its own field; set the field, not an extra key");
    if (!seen.insert(k).second) throw InvalidArgument(where + " appears twice; a key may appear once");
    if (v.find_first_of("\n\r") != std::string::npos)
      throw InvalidArgument(where + ": the value contains a line break; allowed: none");
    if (Trim(v) != v)
      throw InvalidArgument(where + ": the value '" + v +
                            "' has leading or trailing whitespace, which reading drops; allowed: none");
  }
}

MiddleburyCalib ParseMiddleburyCalib(const std::string& text, const std::string& source) {
  std::map<std::string, std::string> values;
  std::vector<std::string> order;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::size_t eq = t.find('=');
    if (eq == std::string::npos)
      throw FormatError("'" + source + "': line " + std::to_string(line_no) + " '" + t +
                        "' is not of the form key=value");
    const std::string key = Trim(t.substr(0, eq));
    if (key.empty()) throw FormatError("'" + source + "': line " + std::to_string(line_no) + " has an empty key");
    if (values.count(key)) throw FormatError("'" + source + "': key '" + key + "' appears twice");
    values[key] = Trim(t.substr(eq + 1));
    order.push_back(key);
  }
  auto required = [&](const char* key) -> const std::string& {
    auto it = values.find(key);
    if (it == values.end())
      throw FormatError("'" + source + "': required key '" + key +
                        "' is missing (a Middlebury calib.txt needs cam0, cam1, doffs, baseline, width, height, ndisp)");
    return it->second;
  };
  MiddleburyCalib c;
  c.cam0 = ParseMatrix3(required("cam0"), source, "cam0");
  c.cam1 = ParseMatrix3(required("cam1"), source, "cam1");
  c.doffs = ParseNumber(required("doffs"), source, "doffs");
  c.baseline = ParseNumber(required("baseline"), source, "baseline");
  c.width = ParseInt(required("width"), source, "width");
  c.height = ParseInt(required("height"), source, "height");
  c.ndisp = ParseInt(required("ndisp"), source, "ndisp");
  for (const char* key : {"width", "height", "ndisp"}) {
    if (ParseInt(values[key], source, key) < 1)
      throw FormatError("'" + source + "': key '" + key + "': must be at least 1, got " + values[key]);
  }
  auto optional_number = [&](const char* key) -> std::optional<double> {
    auto it = values.find(key);
    if (it == values.end()) return std::nullopt;
    return ParseNumber(it->second, source, key);
  };
  if (values.count("isint")) {
    c.isint = ParseInt(values["isint"], source, "isint");
    if (*c.isint != 0 && *c.isint != 1)
      throw FormatError("'" + source + "': key 'isint': must be 0 or 1, got " + values["isint"]);
  }
  c.vmin = optional_number("vmin");
  c.vmax = optional_number("vmax");
  c.dyavg = optional_number("dyavg");
  c.dymax = optional_number("dymax");
  if (!(c.baseline > 0))
    throw FormatError("'" + source + "': key 'baseline': must be > 0 (mm), got " + Trim(values["baseline"]));
  if (c.vmin && c.vmax && *c.vmin > *c.vmax)
    throw FormatError("'" + source + "': vmin (" + Trim(values["vmin"]) + ") is greater than vmax (" +
                      Trim(values["vmax"]) + ")");
  for (const std::string& key : order)
    if (!KnownCalibKeys().count(key)) c.extra.emplace_back(key, values[key]);
  return c;
}

MiddleburyCalib ReadMiddleburyCalib(const std::string& path) {
  return ParseMiddleburyCalib(TextOf(detail::ReadFileBytes(path, "ReadMiddleburyCalib", kMaxCalibBytes)), path);
}

void WriteMiddleburyCalib(const std::string& path, const MiddleburyCalib& calib) {
  calib.Check();
  std::string s;
  s += "cam0=" + FormatMatrix3(calib.cam0) + "\n";
  s += "cam1=" + FormatMatrix3(calib.cam1) + "\n";
  s += "doffs=" + FormatNumber(calib.doffs) + "\n";
  s += "baseline=" + FormatNumber(calib.baseline) + "\n";
  s += "width=" + std::to_string(calib.width) + "\n";
  s += "height=" + std::to_string(calib.height) + "\n";
  s += "ndisp=" + std::to_string(calib.ndisp) + "\n";
  if (calib.isint) s += "isint=" + std::to_string(*calib.isint) + "\n";
  if (calib.vmin) s += "vmin=" + FormatNumber(*calib.vmin) + "\n";
  if (calib.vmax) s += "vmax=" + FormatNumber(*calib.vmax) + "\n";
  if (calib.dyavg) s += "dyavg=" + FormatNumber(*calib.dyavg) + "\n";
  if (calib.dymax) s += "dymax=" + FormatNumber(*calib.dymax) + "\n";
  for (const auto& [k, v] : calib.extra) s += k + "=" + v + "\n";
  detail::WriteFileBytes(path, "WriteMiddleburyCalib", s, {});
}

// ---------------------------------------------------------------------------
// KITTI
// ---------------------------------------------------------------------------

double KittiCalib::Focal(int i) const {
  if (i < 0 || i > 3 || !P[i]) throw InvalidArgument("KittiCalib: P" + std::to_string(i) + " is not present");
  return (*P[i])(0, 0);
}

double KittiCalib::Baseline(int left, int right) const {
  const double fl = Focal(left), fr = Focal(right);
  if (fl == 0.0 || fr == 0.0) throw InvalidArgument("KittiCalib: focal length is 0, cannot derive a baseline");
  return (*P[left])(0, 3) / fl - (*P[right])(0, 3) / fr;
}

KittiCalib ParseKittiCalib(const std::string& text, const std::string& source) {
  KittiCalib c;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::size_t colon = t.find(':');
    if (colon == std::string::npos) continue;  // not a "key: values" line; KITTI files have none, be lenient
    const std::string key = Trim(t.substr(0, colon));
    int index = -1;
    for (int i = 0; i < 4; ++i)
      if (key == "P" + std::to_string(i) || key == "P_rect_0" + std::to_string(i)) index = i;
    if (index < 0) continue;
    if (c.P[index]) throw FormatError("'" + source + "': key '" + key + "' appears twice");
    const std::vector<std::string> nums = SplitWhitespace(t.substr(colon + 1));
    if (nums.size() != 12)
      throw FormatError("'" + source + "': key '" + key + "': has " + std::to_string(nums.size()) +
                        " numbers; a 3x4 projection matrix needs 12 (row-major)");
    ProjectionMatrix m;
    for (int k = 0; k < 12; ++k) m(k / 4, k % 4) = ParseNumber(nums[k], source, key);
    c.P[index] = m;
  }
  for (int i = 0; i < 2; ++i)
    if (!c.P[i])
      throw FormatError("'" + source + "': required key 'P" + std::to_string(i) +
                        "' is missing (a KITTI calib.txt needs the projection matrices P0 and P1)");
  if (c.Focal(0) <= 0.0)
    throw FormatError("'" + source + "': key 'P0': focal length P0(0,0) must be positive");
  return c;
}

KittiCalib ReadKittiCalib(const std::string& path) {
  return ParseKittiCalib(TextOf(detail::ReadFileBytes(path, "ReadKittiCalib", kMaxCalibBytes)), path);
}

// ---------------------------------------------------------------------------
// Depth
// ---------------------------------------------------------------------------

double DepthFromDisparity(double disparity, double baseline, double focal, double doffs) {
  const double denom = disparity + doffs;
  if (!std::isfinite(denom) || denom <= 0.0) return std::numeric_limits<double>::infinity();
  return baseline * focal / denom;
}

Image<float> DisparityToDepth(const ImageView& disparity, double baseline, double focal, double doffs) {
  if (disparity.type != PixelType::kF32 || disparity.channels != 1)
    throw TypeMismatch("DisparityToDepth: disparity is " + disparity.Describe() + "; allowed: float32 with 1 channel");
  if (disparity.empty()) throw InvalidArgument("DisparityToDepth: disparity is empty");
  if (!std::isfinite(baseline) || baseline <= 0.0)
    throw InvalidArgument("DisparityToDepth: baseline must be finite and > 0, got " + std::to_string(baseline));
  if (!std::isfinite(focal) || focal <= 0.0)
    throw InvalidArgument("DisparityToDepth: focal must be finite and > 0, got " + std::to_string(focal));
  if (!std::isfinite(doffs)) throw InvalidArgument("DisparityToDepth: doffs must be finite");
  Image<float> out(disparity.width, disparity.height);
  for (int y = 0; y < disparity.height; ++y) {
    const float* src = disparity.row<float>(y);
    float* dst = out.row(y);
    for (int x = 0; x < disparity.width; ++x)
      dst[x] = static_cast<float>(DepthFromDisparity(src[x], baseline, focal, doffs));
  }
  return out;
}

}  // namespace segstereo
