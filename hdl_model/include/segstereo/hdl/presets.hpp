// Named device classes: realistic defaults for a Zynq-7020 and a Zynq
// UltraScale+ ZU9EG. Every field of HwOptions stays overridable; a preset
// also states the range its device class supports, and the report warns
// when the options leave it.
#pragma once

#include <string>
#include <vector>

#include "segstereo/hdl/options.hpp"

namespace segstereo::hdl {

struct HwPreset {
  std::string name;
  std::string description;
  double clock_min_hz = 0, clock_max_hz = 0;  // the class's usable fabric clocks
  int ppc_max = 1;                             // pixels per clock the class sustains
  HwOptions options;                           // the defaults
};

// "z7020" or "zu9eg"; anything else throws InvalidArgument listing the names.
HwPreset Preset(const std::string& name);
std::vector<std::string> PresetNames();

// Human-readable warnings when `options` leave the preset's class (clock,
// pixels per clock). Empty when they fit.
std::vector<std::string> PresetWarnings(const HwPreset& preset, const HwOptions& options);

}  // namespace segstereo::hdl
