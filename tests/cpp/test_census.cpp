// CensusImage32: a view's census computed in bands that threads take one at a
// time (the matcher's right view, partly computed ahead by an idle thread).
// The per-row and per-pixel census functions are tested in test_refiner.cpp.
#include <gtest/gtest.h>

#include <random>
#include <thread>
#include <vector>

#include "segstereo/census.hpp"
#include "segstereo/errors.hpp"

namespace segstereo {
namespace {

template <class T>
Image<T> RandomImage(int w, int h, int c, unsigned seed, int max) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, max);
  Image<T> img(w, h, c);
  for (std::size_t i = 0; i < img.size(); ++i) img.data()[i] = static_cast<T>(u(rng));
  return img;
}

// Every word against the definition (CensusPixelReference).
template <class T>
void ExpectDefinition(const CensusImage32& census, const Image<T>& img, const CensusPattern& pat) {
  ASSERT_TRUE(census.complete());
  const Image<std::uint16_t> grey = ToGrey16(img.view());
  const int w = img.width(), h = img.height();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      ASSERT_EQ(census.data()[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)],
                CensusPixelReference(grey, x, y, pat))
          << pat.name << " at " << x << "," << y;
}

TEST(CensusImage32, EveryBandCountGivesTheDefinition) {
  const auto rgb = RandomImage<std::uint8_t>(61, 37, 3, 5, 255);
  const auto grey16 = RandomImage<std::uint16_t>(23, 9, 1, 6, 65535);
  for (const char* name : {"dense5x5", "sparse9x7"}) {
    const CensusPattern pat = NamedCensus(name);
    for (int bands : {1, 2, 5, 37, 1000}) {
      CensusImage32 a(rgb.view(), pat, bands);
      EXPECT_EQ(a.bands(), std::min(bands, 37));
      EXPECT_FALSE(a.complete());
      a.Finish();
      EXPECT_EQ(a.bands_done(), a.bands());
      EXPECT_FALSE(a.ComputeNext());  // nothing left
      ExpectDefinition(a, rgb, pat);
      CensusImage32 b(grey16.view(), pat, bands);
      b.Finish();
      ExpectDefinition(b, grey16, pat);
    }
  }
}

TEST(CensusImage32, BandsTakenByManyThreadsGiveTheSameWords) {
  const auto img = RandomImage<std::uint8_t>(97, 83, 3, 11, 255);
  const CensusPattern pat = NamedCensus("dense5x5");
  CensusImage32 one(img.view(), pat, 1);
  one.Finish();
  for (int round = 0; round < 5; ++round) {
    CensusImage32 many(img.view(), pat, 29);
    std::vector<std::thread> helpers;
    for (int t = 0; t < 3; ++t)
      helpers.emplace_back([&] {
        while (many.ComputeNext()) {
        }
      });
    many.Finish();  // waits for the bands the helpers are still computing
    ASSERT_TRUE(many.complete());
    for (std::thread& th : helpers) th.join();
    for (std::size_t i = 0; i < img.size() / 3; ++i) ASSERT_EQ(many.data()[i], one.data()[i]) << i;
  }
}

TEST(CensusImage32, BadInputThrows) {
  const auto img = RandomImage<std::uint8_t>(8, 8, 1, 1, 255);
  EXPECT_THROW(CensusImage32(img.view(), NamedCensus("dense7x7"), 2), InvalidArgument);  // 48 comparisons
  EXPECT_THROW(CensusImage32(ImageView(), NamedCensus("dense5x5"), 2), InvalidArgument);
  const auto f = RandomImage<float>(8, 8, 1, 1, 1);
  EXPECT_THROW(CensusImage32(f.view(), NamedCensus("dense5x5"), 2), Error);  // not an input type
}

}  // namespace
}  // namespace segstereo
