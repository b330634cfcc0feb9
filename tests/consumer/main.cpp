// Uses the installed headers and library; exits 0 only if they behave.
#include <segstereo/evaluate.hpp>
#include <segstereo/image.hpp>
#include <segstereo/stereo_matcher.hpp>
#include <segstereo/synth.hpp>

#include <iostream>

int main() {
  segstereo::Image<float> bad(2, 2);
  try {
    segstereo::CheckInputImage(bad.view(), "left");
    std::cerr << "float image was accepted\n";
    return 1;
  } catch (const segstereo::TypeMismatch&) {
  }
  segstereo::SynthOptions so;
  so.width = 160;
  so.height = 120;
  const segstereo::SynthScene s = segstereo::RenderSynthScene(so);
  segstereo::MatcherOptions options;
  options.max_disparity = s.ndisp;
  const segstereo::MatchResult r = segstereo::StereoMatcher(options).Compute(s.left.view(), s.right.view());
  const segstereo::EvalResult m = segstereo::Evaluate(r.disparity.view(), s.gt.view(), s.nonocc.view());
  // The video loop of the README: one matcher that keeps its buffers, one result painted in place.
  const segstereo::StereoMatcher matcher(options, /*keep_buffers=*/true);
  segstereo::MatchResult frame;
  for (int k = 0; k < 2; ++k) matcher.Compute(s.left.view(), s.right.view(), &frame);
  if (!(frame.planes.size() == r.planes.size() && frame.disparity.size() == r.disparity.size())) {
    std::cerr << "the video loop gave another result\n";
    return 1;
  }
  for (std::size_t i = 0; i < r.disparity.size(); ++i) {
    const float a = r.disparity.data()[i], b = frame.disparity.data()[i];
    if (!(a == b || (a != a && b != b) || (a > 1e30f && b > 1e30f))) {
      std::cerr << "the video loop's disparity differs at " << i << "\n";
      return 1;
    }
  }
  // A preset from the installed library: the fast settings segment in grey.
  segstereo::MatcherOptions fast = segstereo::PresetMatcherOptions(segstereo::ParseMatcherPreset("fast"));
  fast.max_disparity = s.ndisp;
  const segstereo::MatchResult f = segstereo::StereoMatcher(fast).Compute(s.left.view(), s.right.view());
  const segstereo::EvalResult fm = segstereo::Evaluate(f.disparity.view(), s.gt.view(), s.nonocc.view());
  if (fast.segmenter.colour || !(fm.bad2_0 < 20.0)) {
    std::cerr << "the fast preset is not grey or failed: bad2.0 " << fm.bad2_0 << " %\n";
    return 1;
  }
  std::cout << "consumer ok: " << s.left.view().Describe() << ", bad2.0 " << m.bad2_0 << " %\n";
  return m.bad2_0 < 20.0 ? 0 : 1;
}
