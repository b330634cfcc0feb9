#include "segstereo/hdl/presets.hpp"

#include <cmath>
#include <string>

#include "segstereo/errors.hpp"

namespace segstereo::hdl {

namespace {

std::string Mhz(double hz) {
  const double m = hz / 1e6;
  return std::to_string(static_cast<long long>(std::llround(m))) + " MHz";
}

}  // namespace

std::vector<std::string> PresetNames() { return {"z7020", "zu9eg"}; }

HwPreset Preset(const std::string& name) {
  HwPreset p;
  p.name = name;
  HwOptions& o = p.options;
  o.preset = name;
  if (name == "z7020") {
    // Zynq-7020 (Artix-7 fabric): 53k LUTs, 220 DSP48E1, 140 BRAM36; two
    // Cortex-A9 at 667 MHz; 64-bit AXI HP ports to DDR3.
    p.description = "Zynq-7020 class: 100-150 MHz fabric, 1-2 pixels per clock, 140 BRAM36, Cortex-A9 at 667 MHz";
    p.clock_min_hz = 100e6;
    p.clock_max_hz = 150e6;
    p.ppc_max = 2;
    o.clock_hz = 150e6;
    o.ppc = 1;
    o.bram36_available = 140;
    o.axi_bits = 64;
    o.cpu_clock_hz = 667e6;
    o.cpu_cores = 2;
    o.dp_engine = DpEngine::kFabric;
    o.dp_cells_per_clock = 8;  // a small array: 8 PEs x 16 predecessors
  } else if (name == "zu9eg") {
    // Zynq UltraScale+ ZU9EG: 274k LUTs, 2520 DSP48E2, 912 BRAM36; four
    // Cortex-A53 at 1.2 GHz; 128-bit AXI HP ports to DDR4.
    p.description = "ZU9EG class: 200-300 MHz fabric, 1-8 pixels per clock, 912 BRAM36, Cortex-A53 at 1.2 GHz";
    p.clock_min_hz = 200e6;
    p.clock_max_hz = 300e6;
    p.ppc_max = 8;
    o.clock_hz = 250e6;
    o.ppc = 4;
    o.bram36_available = 912;
    o.axi_bits = 128;
    o.cpu_clock_hz = 1.2e9;
    o.cpu_cores = 4;
    o.dp_engine = DpEngine::kFabric;
    o.dp_cells_per_clock = 32;
  } else {
    std::string names;
    for (const std::string& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw InvalidArgument("unknown hardware preset '" + name + "'; allowed: " + names);
  }
  return p;
}

std::vector<std::string> PresetWarnings(const HwPreset& p, const HwOptions& o) {
  std::vector<std::string> w;
  if (o.clock_hz < p.clock_min_hz * (1 - 1e-9) || o.clock_hz > p.clock_max_hz * (1 + 1e-9))
    w.push_back("clock " + Mhz(o.clock_hz) + " is outside the " + p.name + " class's " + Mhz(p.clock_min_hz) + " - " +
                Mhz(p.clock_max_hz));
  if (o.ppc > p.ppc_max)
    w.push_back(std::to_string(o.ppc) + " pixels per clock is more than the " + p.name + " class sustains (" +
                std::to_string(p.ppc_max) + ")");
  return w;
}

}  // namespace segstereo::hdl
