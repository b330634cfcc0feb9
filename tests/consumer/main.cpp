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
  std::cout << "consumer ok: " << s.left.view().Describe() << ", bad2.0 " << m.bad2_0 << " %\n";
  return m.bad2_0 < 20.0 ? 0 : 1;
}
