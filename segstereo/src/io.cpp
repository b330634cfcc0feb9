#include "segstereo/io.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io_util.hpp"

namespace segstereo {

namespace fs = std::filesystem;

namespace detail {

void RequireReadableFile(const std::string& path, const char* what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw FileNotFound(std::string(what) + ": no such file: '" + path + "'");
  if (fs::is_directory(st)) throw IoError(std::string(what) + ": '" + path + "' is a directory, not a file");
}

std::vector<char> ReadFileBytes(const std::string& path, const char* what, std::uint64_t max_bytes) {
  RequireReadableFile(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(std::string(what) + ": cannot open '" + path + "' for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError(std::string(what) + ": cannot determine the size of '" + path + "'");
  if (static_cast<std::uint64_t>(size) > max_bytes)
    throw FormatError(std::string(what) + ": '" + path + "' is " + std::to_string(size) +
                      " bytes, more than the " + std::to_string(max_bytes) + " this kind of file can plausibly have");
  in.seekg(0, std::ios::beg);
  std::vector<char> bytes(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(bytes.data(), size))
    throw IoError(std::string(what) + ": error reading '" + path + "'");
  return bytes;
}

namespace {

// Writes all of [data, data + size) to fd; false with errno set on failure.
bool WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

std::string ErrnoText(int err) { return std::strerror(err); }

}  // namespace

void WriteFileBytes(const std::string& path, const char* what, const std::string& header, const char* body,
                    std::size_t body_size) {
  const std::string where = std::string(what) + ": cannot write '" + path + "': ";
  // Through a symbolic link, the file it points to is written (the link
  // stays), also when that file does not exist yet.
  fs::path target = path;
  std::error_code ec;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    const fs::path to = fs::read_symlink(target, ec);
    if (ec) break;
    target = to.is_absolute() ? to : target.parent_path() / to;
  }
  struct stat st {};
  const bool exists = ::stat(target.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) throw IoError(where + "it is a directory, not a file");
  auto write_in_place = [&](int flags) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC | flags);
    if (fd < 0) throw IoError(where + ErrnoText(errno));
    const bool ok = WriteAll(fd, header.data(), header.size()) && WriteAll(fd, body, body_size);
    const int err = errno;
    if (::close(fd) != 0 || !ok) throw IoError(where + ErrnoText(ok ? errno : err));
  };
  // A device or pipe (/dev/stdout, a FIFO) has no old contents to keep and
  // must not be replaced by a file: written directly.
  if (exists && !S_ISREG(st.st_mode)) return write_in_place(0);
  // As opening it for writing would, refuse a target we may not write.
  if (exists && ::access(target.c_str(), W_OK) != 0) throw IoError(where + ErrnoText(errno));

  // The new contents go to a temporary file in the same directory, which
  // then replaces the target in one rename: a failed write (full disk, file
  // size limit) leaves the old file as it was, never a truncated one.
  // The name is unique among the process's writers (pid, counter) and short
  // enough for any file name length limit.
  static std::atomic<std::uint64_t> counter{0};
  const std::string name = target.filename().string();
  const std::string suffix = ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  const fs::path tmp = target.parent_path() / ("." + name.substr(0, 200) + suffix);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    // A writable file in a directory we may not add to: overwritten in place
    // as before (without the protection; refusing would be a new failure).
    if (err == EACCES && exists) return write_in_place(O_TRUNC);
    const std::string dir = target.parent_path().empty() ? std::string(".") : target.parent_path().string();
    throw IoError(where + ErrnoText(err) +
                  (err == ENOENT   ? " (the directory '" + dir + "' does not exist)"
                   : err == ENOTDIR ? " (a part of the directory '" + dir + "' is not a directory)"
                                    : std::string()));
  }
  auto fail = [&](int err, const char* step) {
    ::unlink(tmp.c_str());
    throw IoError(where + step + ErrnoText(err));
  };
  if (exists) (void)::fchmod(fd, st.st_mode & 07777);  // the old file's permissions, as overwriting keeps them
  if (!WriteAll(fd, header.data(), header.size()) || !WriteAll(fd, body, body_size)) {
    const int err = errno;
    ::close(fd);
    fail(err, "");
  }
  if (::close(fd) != 0) fail(errno, "");
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail(errno, "replacing it failed: ");
}

void WriteFileBytes(const std::string& path, const char* what, const std::string& header,
                    const std::vector<char>& body) {
  WriteFileBytes(path, what, header, body.data(), body.size());
}

}  // namespace detail

namespace {

bool HostIsLittleEndian() {
  const std::uint16_t probe = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

void ByteSwap32(char* p, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i, p += 4) {
    std::swap(p[0], p[3]);
    std::swap(p[1], p[2]);
  }
}

// Reads whitespace-separated header tokens, skipping '#' comments to the end
// of the line (some writers put them there; the PFM "spec" is informal).
class HeaderTokenizer {
 public:
  explicit HeaderTokenizer(const std::vector<char>& bytes) : bytes_(bytes) {}

  // Next token; empty when the file ends first.
  std::string Next() {
    for (;;) {
      while (pos_ < bytes_.size() && IsSpace(bytes_[pos_])) ++pos_;
      if (pos_ < bytes_.size() && bytes_[pos_] == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
        continue;
      }
      break;
    }
    const std::size_t start = pos_;
    // Tokens are short; a long run of non-space bytes means this is not a text header.
    while (pos_ < bytes_.size() && !IsSpace(bytes_[pos_]) && pos_ - start < 64) ++pos_;
    return std::string(bytes_.data() + start, pos_ - start);
  }
  std::size_t pos() const { return pos_; }

  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

 private:
  const std::vector<char>& bytes_;
  std::size_t pos_ = 0;
};

std::string Printable(const std::string& token) {
  std::string s;
  for (char c : token) s += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return s.empty() ? std::string("<end of file>") : "'" + s + "'";
}

int ParsePfmSize(const std::string& token, const char* which, const std::string& path) {
  const std::string where = "ReadPfm: '" + path + "': ";
  if (token.empty()) throw FormatError(where + "header ends before the " + which);
  std::size_t i = (token[0] == '+' || token[0] == '-') ? 1 : 0;
  if (i == token.size() || token.find_first_not_of("0123456789", i) != std::string::npos)
    throw FormatError(where + which + " " + Printable(token) + " is not a whole number");
  if (token[0] == '-' && token.find_first_not_of('0', 1) != std::string::npos)
    throw FormatError(where + which + " " + token + " is negative; it must be at least 1");
  const std::string digits = token.substr(i);
  const std::size_t first_nonzero = digits.find_first_not_of('0');
  if (first_nonzero == std::string::npos) throw FormatError(where + which + " is 0; it must be at least 1");
  // More than 10 significant digits cannot fit an int; compare before converting.
  if (digits.size() - first_nonzero > 10 ||
      std::strtoll(digits.c_str(), nullptr, 10) > std::numeric_limits<int>::max())
    throw FormatError(where + which + " " + token + " is absurdly large (the limit is " +
                      std::to_string(std::numeric_limits<int>::max()) + ")");
  return static_cast<int>(std::strtoll(digits.c_str(), nullptr, 10));
}

}  // namespace

Image<float> ReadPfm(const std::string& path) {
  // Header first from a bounded prefix, then the file size is checked against
  // it: a corrupt header must not make us allocate gigabytes.
  detail::RequireReadableFile(path, "ReadPfm");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("ReadPfm: cannot open '" + path + "' for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff file_size_signed = in.tellg();
  if (file_size_signed < 0) throw IoError("ReadPfm: cannot determine the size of '" + path + "'");
  const auto file_size = static_cast<std::uint64_t>(file_size_signed);
  in.seekg(0, std::ios::beg);
  constexpr std::uint64_t kMaxHeader = 64 * 1024;
  std::vector<char> head(static_cast<std::size_t>(std::min(file_size, kMaxHeader)));
  if (!head.empty() && !in.read(head.data(), static_cast<std::streamsize>(head.size())))
    throw IoError("ReadPfm: error reading '" + path + "'");

  const std::string where = "ReadPfm: '" + path + "': ";
  HeaderTokenizer tok(head);
  const std::string magic = tok.Next();
  int channels = 0;
  if (magic == "Pf") channels = 1;
  else if (magic == "PF") channels = 3;
  else
    throw FormatError(where + "bad magic " + Printable(magic) + "; a PFM file starts with 'Pf' (grey) or 'PF' (colour)");
  const int width = ParsePfmSize(tok.Next(), "width", path);
  const int height = ParsePfmSize(tok.Next(), "height", path);
  const std::string scale_token = tok.Next();
  if (scale_token.empty()) throw FormatError(where + "header ends before the scale");
  char* end = nullptr;
  errno = 0;
  const double scale = std::strtod(scale_token.c_str(), &end);
  if (end != scale_token.c_str() + scale_token.size() || !std::isfinite(scale))
    throw FormatError(where + "scale " + Printable(scale_token) + " is not a finite number");
  if (scale == 0.0)
    throw FormatError(where + "scale is 0; its sign must give the byte order (negative = little-endian)");

  // Exactly one whitespace character ends the header.
  std::size_t data_offset = tok.pos();
  if (data_offset >= head.size()) {
    if (head.size() == kMaxHeader) throw FormatError(where + "header is longer than 64 KiB");
    throw FormatError(where + "truncated: no pixel data after the header");
  }
  const char terminator = head[data_offset];
  ++data_offset;

  // width * height < 2^62 fits; a product beyond the file size cannot be
  // satisfied, and checking that first keeps "* channels * 4" from overflowing.
  const std::uint64_t pixels = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  const std::uint64_t expected =
      pixels > file_size ? std::numeric_limits<std::uint64_t>::max() : pixels * static_cast<std::uint64_t>(channels) * 4;
  std::uint64_t available = file_size - data_offset;
  // Tolerate a "\r\n" line end (files written on Windows) when the byte count says so.
  if (terminator == '\r' && available == expected + 1 && data_offset < head.size() && head[data_offset] == '\n') {
    ++data_offset;
    --available;
  }
  const std::string dims = std::to_string(width) + "x" + std::to_string(height) + "x" + std::to_string(channels);
  if (available < expected) {
    const std::string need = pixels > file_size ? std::string("more bytes of data than the file has")
                                                : std::to_string(expected) + " bytes of data";
    throw FormatError(where + "truncated: the header says " + dims + " floats (" + need +
                      ") but the file has only " + std::to_string(available) + " bytes after the header");
  }
  if (available > expected) {
    // PFM allows nothing between the scale line and the data. Extra bytes
    // that are a line of text there (a comment some writers add) are named
    // as such; otherwise the header's size is the likely culprit.
    const std::uint64_t extra = available - expected;
    const char* text = head.data() + data_offset;
    const std::size_t in_head = head.size() - std::min<std::size_t>(head.size(), data_offset);
    bool is_text = extra <= in_head;
    for (std::size_t k = 0; is_text && k < extra; ++k)
      is_text = std::isprint(static_cast<unsigned char>(text[k])) || HeaderTokenizer::IsSpace(text[k]);
    if (is_text && (text[0] == '#' || text[extra - 1] == '\n' || text[extra - 1] == '\r')) {
      std::string line(text, static_cast<std::size_t>(std::min<std::uint64_t>(extra, 40)));
      line = line.substr(0, line.find_first_of("\r\n"));
      throw FormatError(where + "comment or extra text after the scale line ('" + line + "', " +
                        std::to_string(extra) + " bytes); the pixel data must follow the scale line directly");
    }
    throw FormatError(where + std::to_string(extra) + " unexpected bytes after the " + std::to_string(expected) +
                      " bytes of data the header (" + dims + ") announces; the header's size is probably wrong");
  }

  Image<float> image(width, height, channels);
  const std::size_t row_samples = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  const std::size_t row_bytes = row_samples * 4;
  in.clear();
  in.seekg(static_cast<std::streamoff>(data_offset), std::ios::beg);
  const bool swap = (scale < 0) != HostIsLittleEndian();
  // File rows go bottom to top.
  for (int r = 0; r < height; ++r) {
    char* dst = reinterpret_cast<char*>(image.row(height - 1 - r));
    if (!in.read(dst, static_cast<std::streamsize>(row_bytes)))
      throw IoError(where + "error reading pixel data (row " + std::to_string(r) + " from the bottom)");
    if (swap) ByteSwap32(dst, row_samples);
  }
  return image;
}

void WritePfm(const std::string& path, const ImageView& image) {
  if (image.type != PixelType::kF32)
    throw TypeMismatch("WritePfm: '" + path + "': pixel type " + PixelTypeName(image.type) +
                       " is not supported; allowed: float32");
  if (image.channels != 1 && image.channels != 3)
    throw TypeMismatch("WritePfm: '" + path + "': " + std::to_string(image.channels) +
                       " channels is not supported; allowed: 1 (Pf) or 3 (PF)");
  if (image.empty())
    throw InvalidArgument("WritePfm: '" + path + "': image is empty (" + image.Describe() +
                          "); width and height must be at least 1");
  const std::string header = std::string(image.channels == 1 ? "Pf" : "PF") + "\n" + std::to_string(image.width) +
                             " " + std::to_string(image.height) + "\n-1\n";
  const std::size_t row_samples = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.channels);
  const std::size_t row_bytes = row_samples * 4;
  std::vector<char> body(row_bytes * static_cast<std::size_t>(image.height));
  for (int r = 0; r < image.height; ++r) {
    char* dst = body.data() + static_cast<std::size_t>(r) * row_bytes;
    std::memcpy(dst, image.row<float>(image.height - 1 - r), row_bytes);
    if (!HostIsLittleEndian()) ByteSwap32(dst, row_samples);
  }
  detail::WriteFileBytes(path, "WritePfm", header, body);
}

// ---------------------------------------------------------------------------
// OpenCV-backed images.
// ---------------------------------------------------------------------------

namespace {

cv::Mat ImreadOrThrow(const std::string& path, int flags, const char* what) {
  detail::RequireReadableFile(path, what);
  cv::Mat mat;
  try {
    mat = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw FormatError(std::string(what) + ": '" + path + "': cannot decode the image: " + e.what());
  }
  if (mat.empty())
    throw FormatError(std::string(what) + ": '" + path +
                      "': cannot decode the image (not an image format OpenCV reads, or a corrupt file)");
  return mat;
}

template <class T>
Image<T> MatToImage(const cv::Mat& mat) {
  Image<T> out(mat.cols, mat.rows, mat.channels());
  const std::size_t row_bytes = static_cast<std::size_t>(out.stride_bytes());
  for (int y = 0; y < mat.rows; ++y) std::memcpy(out.row(y), mat.ptr(y), row_bytes);
  return out;
}

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Encodes in memory, then writes as every writer here does (a failed write
// leaves the old file; cv::imwrite would truncate it first).
void EncodeAndWrite(const std::string& path, const char* what, const std::string& ext, const cv::Mat& mat) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext, mat, bytes);
  } catch (const cv::Exception& e) {
    throw IoError(std::string(what) + ": '" + path + "': cannot encode the image: " + e.what());
  }
  if (!ok) throw IoError(std::string(what) + ": '" + path + "': cannot encode the image as " + ext);
  detail::WriteFileBytes(path, what, std::string(), reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace

ReadMode ParseReadMode(const std::string& name) {
  const std::string n = Lowercase(name);
  if (n == "unchanged") return ReadMode::kUnchanged;
  if (n == "grey" || n == "gray") return ReadMode::kGrey;
  if (n == "colour" || n == "color") return ReadMode::kColour;
  throw InvalidArgument("read mode '" + name + "' is not supported; allowed: 'unchanged', 'grey', 'colour'");
}

LoadedImage ReadImage(const std::string& path, ReadMode mode) {
  int flags = cv::IMREAD_UNCHANGED;
  if (mode == ReadMode::kGrey) flags = cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH | cv::IMREAD_IGNORE_ORIENTATION;
  if (mode == ReadMode::kColour) flags = cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH | cv::IMREAD_IGNORE_ORIENTATION;
  cv::Mat mat = ImreadOrThrow(path, flags, "ReadImage");
  if (mat.depth() != CV_8U && mat.depth() != CV_16U)
    throw FormatError("ReadImage: '" + path + "': sample depth " + cv::typeToString(mat.type()) +
                      " is not supported; allowed: 8-bit or 16-bit unsigned images");
  cv::Mat rgb;
  switch (mat.channels()) {
    case 1: rgb = mat; break;
    case 3: cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB); break;  // alpha dropped
    default:
      throw FormatError("ReadImage: '" + path + "': " + std::to_string(mat.channels()) +
                        " channels is not supported; allowed: 1, 3 or 4 (alpha dropped)");
  }
  LoadedImage out;
  if (rgb.depth() == CV_16U) {
    out.type = PixelType::kU16;
    out.u16 = MatToImage<std::uint16_t>(rgb);
  } else {
    out.type = PixelType::kU8;
    out.u8 = MatToImage<std::uint8_t>(rgb);
  }
  return out;
}

void WriteImage(const std::string& path, const ImageView& image) {
  const std::string ext = Lowercase(fs::path(path).extension().string());
  const std::string where = "WriteImage: '" + path + "': ";
  if (ext != ".png" && ext != ".ppm" && ext != ".pgm")
    throw InvalidArgument(where + "extension '" + ext + "' is not supported; allowed: .png, .ppm, .pgm");
  if (image.type != PixelType::kU8 && image.type != PixelType::kU16)
    throw TypeMismatch(where + "pixel type " + PixelTypeName(image.type) + " is not supported; allowed: uint8 or uint16");
  if (image.empty())
    throw InvalidArgument(where + "image is empty (" + image.Describe() + "); width and height must be at least 1");
  const int c = image.channels;
  if (ext == ".png" && c != 1 && c != 3 && c != 4)
    throw TypeMismatch(where + std::to_string(c) + " channels is not supported for PNG; allowed: 1, 3 or 4");
  if (ext == ".ppm" && c != 3)
    throw TypeMismatch(where + std::to_string(c) + " channels is not supported for PPM; allowed: 3 (RGB)");
  if (ext == ".pgm" && c != 1)
    throw TypeMismatch(where + std::to_string(c) + " channels is not supported for PGM; allowed: 1 (grey)");

  // Copy row by row: the view may have any (even negative) stride, cv::Mat may not.
  const int depth = image.type == PixelType::kU16 ? CV_16U : CV_8U;
  cv::Mat mat(image.height, image.width, CV_MAKETYPE(depth, c));
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(c) *
                                BytesPerSample(image.type);
  for (int y = 0; y < image.height; ++y) std::memcpy(mat.ptr(y), image.row<std::uint8_t>(y), row_bytes);
  if (c == 3) cv::cvtColor(mat, mat, cv::COLOR_RGB2BGR);
  if (c == 4) cv::cvtColor(mat, mat, cv::COLOR_RGBA2BGRA);
  EncodeAndWrite(path, "WriteImage", ext, mat);
}

// ---------------------------------------------------------------------------
// KITTI disparity PNG.
// ---------------------------------------------------------------------------

DisparityImage ReadKittiDisparity(const std::string& path) {
  const cv::Mat mat = ImreadOrThrow(path, cv::IMREAD_UNCHANGED, "ReadKittiDisparity");
  if (mat.type() != CV_16UC1)
    throw FormatError("ReadKittiDisparity: '" + path + "': image is " + cv::typeToString(mat.type()) +
                      "; a KITTI disparity PNG is 16-bit, 1 channel (CV_16UC1)");
  DisparityImage out(mat.cols, mat.rows);
  for (int y = 0; y < mat.rows; ++y) {
    const std::uint16_t* src = mat.ptr<std::uint16_t>(y);
    float* dst = out.row(y);
    for (int x = 0; x < mat.cols; ++x)
      dst[x] = src[x] == 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(src[x]) / 256.0f;
  }
  return out;
}

void WriteKittiDisparity(const std::string& path, const ImageView& disparity) {
  const std::string where = "WriteKittiDisparity: '" + path + "': ";
  if (disparity.type != PixelType::kF32 || disparity.channels != 1)
    throw TypeMismatch(where + "disparity is " + disparity.Describe() + "; allowed: float32 with 1 channel");
  if (disparity.empty())
    throw InvalidArgument(where + "disparity is empty; width and height must be at least 1");
  if (Lowercase(fs::path(path).extension().string()) != ".png")
    throw InvalidArgument(where + "the file name must end in .png (KITTI disparities are 16-bit PNGs)");
  cv::Mat mat(disparity.height, disparity.width, CV_16UC1);
  for (int y = 0; y < disparity.height; ++y) {
    const float* src = disparity.row<float>(y);
    std::uint16_t* dst = mat.ptr<std::uint16_t>(y);
    for (int x = 0; x < disparity.width; ++x) {
      const float d = src[x];
      const auto at = [&] { return " at (x=" + std::to_string(x) + ", y=" + std::to_string(y) + ")"; };
      if (d == std::numeric_limits<float>::infinity()) {
        dst[x] = 0;
        continue;
      }
      if (std::isnan(d)) throw InvalidArgument(where + "NaN disparity" + at() + "; use +inf for invalid pixels");
      if (d < 0) throw InvalidArgument(where + "negative disparity " + std::to_string(d) + at() +
                                       "; KITTI PNGs hold 0 <= d < 256 (+inf = invalid)");
      // Range check before lround: a huge d would overflow it.
      if (static_cast<double>(d) * 256.0 >= 65535.5)
        throw InvalidArgument(where + "disparity " + std::to_string(d) + at() +
                              " is too large; KITTI PNGs hold at most 65535/256 = 255.996");
      const long v = std::lround(static_cast<double>(d) * 256.0);
      // A valid pixel must stay valid: 0 is the invalid code.
      dst[x] = static_cast<std::uint16_t>(v == 0 ? 1 : v);
    }
  }
  EncodeAndWrite(path, "WriteKittiDisparity", ".png", mat);
}

}  // namespace segstereo
