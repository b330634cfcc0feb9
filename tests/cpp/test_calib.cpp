#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "segstereo/calib.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::TempDir;
using testing::WriteBytes;

using testing::ExpectThrowWith;

const char* kAdirondackQ =
    "cam0=[1038.018 0 322.037; 0 1038.018 243.393; 0 0 1]\n"
    "cam1=[1038.018 0 375.308; 0 1038.018 243.393; 0 0 1]\n"
    "doffs=53.271\n"
    "baseline=176.252\n"
    "width=718\n"
    "height=496\n"
    "ndisp=73\n"
    "isint=0\n"
    "vmin=8\n"
    "vmax=65\n"
    "dyavg=0.184\n"
    "dymax=0.423\n";

TEST(MiddleburyCalib, ParsesEveryKey) {
  const MiddleburyCalib c = ParseMiddleburyCalib(kAdirondackQ, "calib.txt");
  EXPECT_EQ(c.cam0(0, 0), 1038.018);
  EXPECT_EQ(c.cam0(0, 2), 322.037);
  EXPECT_EQ(c.cam0(1, 2), 243.393);
  EXPECT_EQ(c.cam0(2, 2), 1.0);
  EXPECT_EQ(c.cam0(1, 0), 0.0);
  EXPECT_EQ(c.cam1(0, 2), 375.308);
  EXPECT_EQ(c.doffs, 53.271);
  EXPECT_EQ(c.baseline, 176.252);
  EXPECT_EQ(c.width, 718);
  EXPECT_EQ(c.height, 496);
  EXPECT_EQ(c.ndisp, 73);
  ASSERT_TRUE(c.isint && c.vmin && c.vmax && c.dyavg && c.dymax);
  EXPECT_EQ(*c.isint, 0);
  EXPECT_EQ(*c.vmin, 8.0);
  EXPECT_EQ(*c.vmax, 65.0);
  EXPECT_EQ(*c.dyavg, 0.184);
  EXPECT_EQ(*c.dymax, 0.423);
  EXPECT_TRUE(c.extra.empty());
  EXPECT_EQ(c.focal(), 1038.018);
}

TEST(MiddleburyCalib, OptionalKeysMayBeAbsentAndUnknownKeysAreKept) {
  const std::string text =
      "cam0=[1 0 2; 0 1 3; 0 0 1]\ncam1=[1 0 4; 0 1 3; 0 0 1]\ndoffs=2\nbaseline=10\nwidth=4\nheight=3\nndisp=16\n"
      "note=made by hand\n";
  const MiddleburyCalib c = ParseMiddleburyCalib(text, "c.txt");
  EXPECT_FALSE(c.isint || c.vmin || c.vmax || c.dyavg || c.dymax);
  ASSERT_EQ(c.extra.size(), 1u);
  EXPECT_EQ(c.extra[0].first, "note");
  EXPECT_EQ(c.extra[0].second, "made by hand");
}

TEST(MiddleburyCalib, ToleratesWhitespaceVariations) {
  const std::string text =
      "\r\n  cam0 = [ 1038.018  0 322.037 ;0 1038.018 243.393;0 0 1 ]\r\n"
      "cam1=[1038.018\t0 375.308; 0 1038.018 243.393; 0 0 1]\r\n\r\n"
      "# a comment\r\ndoffs= 53.271\r\nbaseline =176.252\r\nwidth=718\r\nheight=496\r\nndisp=73";
  const MiddleburyCalib c = ParseMiddleburyCalib(text, "c.txt");
  EXPECT_EQ(c.cam0(0, 2), 322.037);
  EXPECT_EQ(c.cam1(0, 2), 375.308);
  EXPECT_EQ(c.baseline, 176.252);
  EXPECT_EQ(c.ndisp, 73);
}

TEST(MiddleburyCalib, WriteReadRoundTripIsExact) {
  TempDir dir;
  MiddleburyCalib c = ParseMiddleburyCalib(kAdirondackQ, "calib.txt");
  c.baseline = 0.1 + 0.2;  // needs 17 significant digits
  c.cam0(0, 1) = -1e-300;
  c.extra.emplace_back("comment", "synthetic");
  WriteMiddleburyCalib(dir.file("calib.txt"), c);
  const MiddleburyCalib r = ReadMiddleburyCalib(dir.file("calib.txt"));
  EXPECT_EQ(r.cam0, c.cam0);
  EXPECT_EQ(r.cam1, c.cam1);
  EXPECT_EQ(r.baseline, c.baseline);
  EXPECT_EQ(r.doffs, c.doffs);
  EXPECT_EQ(r.width, c.width);
  EXPECT_EQ(r.height, c.height);
  EXPECT_EQ(r.ndisp, c.ndisp);
  EXPECT_EQ(r.isint, c.isint);
  EXPECT_EQ(r.vmin, c.vmin);
  EXPECT_EQ(r.dymax, c.dymax);
  EXPECT_EQ(r.extra, c.extra);
  // Middlebury's compact number style where the value allows it.
  EXPECT_NE(testing::ReadBytes(dir.file("calib.txt")).find("cam1=[1038.018 0 375.308; 0 1038.018 243.393; 0 0 1]"),
            std::string::npos);
}

TEST(MiddleburyCalib, WriteChecksTheValues) {
  TempDir dir;
  MiddleburyCalib c = ParseMiddleburyCalib(kAdirondackQ, "calib.txt");
  c.ndisp = 0;
  ExpectThrowWith<InvalidArgument>([&] { WriteMiddleburyCalib(dir.file("c.txt"), c); }, {"ndisp"});
  c.ndisp = 10;
  c.baseline = std::numeric_limits<double>::quiet_NaN();
  ExpectThrowWith<InvalidArgument>([&] { WriteMiddleburyCalib(dir.file("c.txt"), c); }, {"baseline"});
  c.baseline = 0;
  ExpectThrowWith<InvalidArgument>([&] { WriteMiddleburyCalib(dir.file("c.txt"), c); }, {"baseline", "> 0"});
  c.baseline = 10;
  c.vmin = 60.0;
  c.vmax = 20.0;
  ExpectThrowWith<InvalidArgument>([&] { WriteMiddleburyCalib(dir.file("c.txt"), c); }, {"vmin", "vmax"});
}

// An extra key or value the reader would refuse or read differently is
// refused on writing (and nothing is written).
TEST(MiddleburyCalib, ExtraKeysMustReadBackAsTheyAre) {
  TempDir dir;
  const MiddleburyCalib base = ParseMiddleburyCalib(kAdirondackQ, "calib.txt");
  struct Case {
    std::string key, value, needle;
  };
  const Case cases[] = {
      {"ndisp ", "5", "whitespace"},        // read back as a second ndisp
      {" cam0", "[1 0 0; 0 1 0; 0 0 1]", "whitespace"},
      {" ", "x", "empty"},                  // empty once trimmed
      {"", "x", "empty"},
      {"#note", "lost", "'#'"},             // read back as a comment
      {"ndisp", "5", "its own field"},      // a known key
      {"vmax", "5", "its own field"},
      {"note", "  padded  ", "whitespace"},  // read back trimmed
      {"note", "tab\t", "whitespace"},
      {"a=b", "c", "'='"},
      {"note", "two\nlines", "line break"},
  };
  for (const Case& c : cases) {
    MiddleburyCalib m = base;
    m.extra.emplace_back(c.key, c.value);
    ExpectThrowWith<InvalidArgument>([&] { m.Check(); }, {"extra key '" + c.key + "'", c.needle});
    ExpectThrowWith<InvalidArgument>([&] { WriteMiddleburyCalib(dir.file("c.txt"), m); }, {c.needle});
    EXPECT_FALSE(std::filesystem::exists(dir.file("c.txt"))) << c.key;
  }
  MiddleburyCalib twice = base;
  twice.extra = {{"note", "a"}, {"note", "b"}};
  ExpectThrowWith<InvalidArgument>([&] { twice.Check(); }, {"'note'", "twice"});
  // What is allowed reads back exactly: inner spaces, '#' and '=' inside the value, an empty value.
  MiddleburyCalib ok = base;
  ok.extra = {{"made by", "hand # not a comment"}, {"formula", "d = f * b / z"}, {"empty", ""}, {"x#y", "1"}};
  WriteMiddleburyCalib(dir.file("ok.txt"), ok);
  EXPECT_EQ(ReadMiddleburyCalib(dir.file("ok.txt")).extra, ok.extra);
}

TEST(MiddleburyCalib, MissingRequiredKeysAreNamed) {
  const std::string full = kAdirondackQ;
  for (const std::string key : {"cam0", "cam1", "doffs", "baseline", "width", "height", "ndisp"}) {
    std::string text;
    std::size_t pos = 0;
    while (pos < full.size()) {
      const std::size_t end = full.find('\n', pos);
      const std::string line = full.substr(pos, end - pos);
      if (line.rfind(key + "=", 0) != 0) text += line + "\n";
      pos = end + 1;
    }
    ExpectThrowWith<FormatError>([&] { ParseMiddleburyCalib(text, "the/calib.txt"); },
                                 {"the/calib.txt", "'" + key + "'", "missing"});
  }
}

TEST(MiddleburyCalib, MalformedValuesNameFileAndKey) {
  const std::string base = "cam0=[1 0 2; 0 1 3; 0 0 1]\ncam1=[1 0 4; 0 1 3; 0 0 1]\ndoffs=2\nbaseline=10\n";
  struct Case {
    std::string text;
    std::string key;
    std::string needle;
  };
  const Case cases[] = {
      {base + "width=4\nheight=3\nndisp=abc\n", "ndisp", "not a number"},
      {base + "width=4.5\nheight=3\nndisp=16\n", "width", "not a whole number"},
      {base + "width=4\nheight=0\nndisp=16\n", "height", "at least 1"},
      {base + "width=4\nheight=3\nndisp=-16\n", "ndisp", "at least 1"},
      {base + "width=4\nheight=3\nndisp=16\nvmin=x\n", "vmin", "not a number"},
      {base + "width=4\nheight=3\nndisp=16\nisint=2\n", "isint", "0 or 1"},
      {base + "width=4\nheight=3\nndisp=16\nbaseline=11\n", "baseline", "twice"},
      {"cam0=[1 0 2; 0 1 3]\n" + base.substr(base.find("cam1")) + "width=4\nheight=3\nndisp=16\n", "cam0", "2 rows"},
      {"cam0=[1 0 2 5; 0 1 3; 0 0 1]\n" + base.substr(base.find("cam1")) + "width=4\nheight=3\nndisp=16\n", "cam0",
       "4 numbers"},
      {"cam0=1 0 2; 0 1 3; 0 0 1\n" + base.substr(base.find("cam1")) + "width=4\nheight=3\nndisp=16\n", "cam0",
       "brackets"},
      {"cam0=[1 0 2; 0 one 3; 0 0 1]\n" + base.substr(base.find("cam1")) + "width=4\nheight=3\nndisp=16\n", "cam0",
       "not a number"},
      {base + "width=4\nheight=3\nndisp=16\nbaseline 10\n", "line 8", "key=value"},
      {base.substr(0, base.find("baseline")) + "baseline=0\nwidth=4\nheight=3\nndisp=16\n", "baseline", "> 0"},
      {base.substr(0, base.find("baseline")) + "baseline=-5\nwidth=4\nheight=3\nndisp=16\n", "baseline", "> 0"},
      {base + "width=4\nheight=3\nndisp=16\nvmin=50\nvmax=20\n", "vmin", "greater than vmax"},
  };
  for (const Case& c : cases)
    ExpectThrowWith<FormatError>([&] { ParseMiddleburyCalib(c.text, "dir/calib.txt"); },
                                 {"dir/calib.txt", c.key, c.needle});
}

TEST(MiddleburyCalib, FileErrors) {
  TempDir dir;
  ExpectThrowWith<FileNotFound>([&] { ReadMiddleburyCalib(dir.file("none.txt")); }, {"none.txt"});
  WriteBytes(dir.file("empty.txt"), "");
  ExpectThrowWith<FormatError>([&] { ReadMiddleburyCalib(dir.file("empty.txt")); }, {"empty.txt", "cam0"});
  WriteBytes(dir.file("big.txt"), std::string(2 << 20, 'x'));
  ExpectThrowWith<FormatError>([&] { ReadMiddleburyCalib(dir.file("big.txt")); }, {"big.txt", "bytes"});
}

TEST(MiddleburyCalib, RealFilesMatchTheirImages) {
  SEGSTEREO_REQUIRE_DATA(path, "middlebury2014_H/ArtL/calib.txt");
  const MiddleburyCalib c = ReadMiddleburyCalib(path);
  EXPECT_EQ(c.width, 694);
  EXPECT_EQ(c.height, 554);
  EXPECT_EQ(c.ndisp, 128);
  EXPECT_EQ(c.doffs, c.cam1(0, 2) - c.cam0(0, 2));  // doffs is the principal point difference
}

const char* kKitti2012 =
    "P0: 7.188560e+02 0.000000e+00 6.071928e+02 0.000000e+00 0.000000e+00 7.188560e+02 1.852157e+02 0.000000e+00 "
    "0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
    "P1: 7.188560e+02 0.000000e+00 6.071928e+02 -3.861448e+02 0.000000e+00 7.188560e+02 1.852157e+02 0.000000e+00 "
    "0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n";

TEST(KittiCalib, ParsesProjectionsFocalAndBaseline) {
  const KittiCalib c = ParseKittiCalib(kKitti2012, "calib.txt");
  ASSERT_TRUE(c.P[0] && c.P[1]);
  EXPECT_FALSE(c.P[2] || c.P[3]);
  EXPECT_EQ((*c.P[1])(0, 3), -386.1448);
  EXPECT_EQ((*c.P[0])(1, 2), 185.2157);
  EXPECT_EQ((*c.P[0])(2, 2), 1.0);
  EXPECT_EQ(c.Focal(0), 718.856);
  EXPECT_DOUBLE_EQ(c.Baseline(0, 1), 386.1448 / 718.856);  // 0.5372 m
  EXPECT_THROW(c.Baseline(2, 3), InvalidArgument);
}

TEST(KittiCalib, FourCamerasAndTheRectNames) {
  const std::string text = std::string(kKitti2012) +
                           "P_rect_02: 700 0 600 44.85 0 700 180 0.2 0 0 1 0.003\n"
                           "P3: 700 0 600 -339.5 0 700 180 2.2 0 0 1 0.003\nR0_rect: 1 0 0 0 1 0 0 0 1\n";
  const KittiCalib c = ParseKittiCalib(text, "calib.txt");
  ASSERT_TRUE(c.P[2] && c.P[3]);
  EXPECT_DOUBLE_EQ(c.Baseline(2, 3), (44.85 + 339.5) / 700.0);
}

TEST(KittiCalib, ErrorsNameFileAndKey) {
  const std::string p0 = std::string(kKitti2012).substr(0, std::string(kKitti2012).find("P1:"));
  ExpectThrowWith<FormatError>([&] { ParseKittiCalib(p0, "k/calib.txt"); }, {"k/calib.txt", "'P1'", "missing"});
  ExpectThrowWith<FormatError>([&] { ParseKittiCalib(p0 + "P1: 1 2 3 4 5 6 7 8 9 10 11\n", "k/calib.txt"); },
                               {"k/calib.txt", "P1", "11 numbers", "12"});
  ExpectThrowWith<FormatError>([&] { ParseKittiCalib(p0 + "P1: 1 2 3 4 5 6 7 x 9 10 11 12\n", "k/calib.txt"); },
                               {"k/calib.txt", "P1", "'x'"});
  ExpectThrowWith<FormatError>([&] { ParseKittiCalib(std::string(kKitti2012) + p0, "k/calib.txt"); }, {"P0", "twice"});
  ExpectThrowWith<FileNotFound>([] { ReadKittiCalib("/no/such/calib.txt"); }, {"/no/such/calib.txt"});
}

TEST(KittiCalib, RealFile) {
  SEGSTEREO_REQUIRE_DATA(path, "kitti2012/000027_10/calib.txt");
  const KittiCalib c = ReadKittiCalib(path);
  EXPECT_GT(c.Focal(0), 500.0);
  EXPECT_NEAR(c.Baseline(0, 1), 0.54, 0.01);  // KITTI's grey cameras are 54 cm apart
}

TEST(Depth, FormulaAndInvalidCases) {
  // Adirondack Q: Z = 176.252 * 1038.018 / (d + 53.271) mm.
  EXPECT_DOUBLE_EQ(DepthFromDisparity(10.0, 176.252, 1038.018, 53.271), 176.252 * 1038.018 / 63.271);
  EXPECT_DOUBLE_EQ(DepthFromDisparity(20.0, 0.5, 700.0, 0.0), 17.5);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(DepthFromDisparity(inf, 0.5, 700.0, 0.0), inf);
  EXPECT_EQ(DepthFromDisparity(std::nan(""), 0.5, 700.0, 0.0), inf);
  EXPECT_EQ(DepthFromDisparity(0.0, 0.5, 700.0, 0.0), inf);
  EXPECT_EQ(DepthFromDisparity(-60.0, 176.0, 1000.0, 53.0), inf);

  Image<float> d(3, 1);
  d.at(0, 0) = 20.0f, d.at(1, 0) = std::numeric_limits<float>::infinity(), d.at(2, 0) = 35.0f;
  const Image<float> z = DisparityToDepth(d.view(), 0.5, 700.0, 0.0);
  EXPECT_FLOAT_EQ(z.at(0, 0), 17.5f);
  EXPECT_EQ(z.at(1, 0), std::numeric_limits<float>::infinity());
  EXPECT_FLOAT_EQ(z.at(2, 0), 10.0f);
  EXPECT_THROW(DisparityToDepth(d.view(), 0.0, 700.0, 0.0), InvalidArgument);
  EXPECT_THROW(DisparityToDepth(d.view(), 0.5, -1.0, 0.0), InvalidArgument);
  Image<std::uint8_t> u8(2, 2);
  EXPECT_THROW(DisparityToDepth(u8.view(), 0.5, 700.0, 0.0), TypeMismatch);
}

}  // namespace
}  // namespace segstereo
