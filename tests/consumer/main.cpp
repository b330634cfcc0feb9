// Uses the installed headers and library; exits 0 only if they behave.
#include <segstereo/image.hpp>

#include <iostream>

int main() {
  segstereo::Image<std::uint8_t> img(7, 5, 3, 42);
  try {
    segstereo::CheckInputImage(img.view(), "left");
  } catch (const segstereo::Error& e) {
    std::cerr << "unexpected error: " << e.what() << "\n";
    return 1;
  }
  segstereo::Image<float> bad(2, 2);
  try {
    segstereo::CheckInputImage(bad.view(), "left");
    std::cerr << "float image was accepted\n";
    return 1;
  } catch (const segstereo::TypeMismatch&) {
  }
  std::cout << "consumer ok: " << img.view().Describe() << "\n";
  return 0;
}
