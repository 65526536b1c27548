// gtos_spiral_lut DIR: builds the spiral table of the default grid (SpiralLut::Build) into
// DIR/spiral_lut_v<format>.bin (SpiralLut::FileName()).
// The build runs it once; the install ships the result as share/gtos/spiral_lut_v*.bin, so that
// installed programs need no writable cache for it (race_setup.h: SharedSpiralLut).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "common/planner/spiral_lut.h"

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: gtos_spiral_lut DIR   (writes DIR/%s)\n", gtos::SpiralLut::FileName().c_str());
    return argc == 2 ? 0 : 2;
  }
  try {
    const gtos::SpiralLut lut = gtos::SpiralLut::Build(gtos::SpiralLutGrid{});
    const std::filesystem::path out = std::filesystem::path(argv[1]) / gtos::SpiralLut::FileName();
    lut.Save(out);
    std::printf("gtos_spiral_lut: %s (%zu of %zu cells invalid)\n", out.c_str(), lut.invalid_cells(), lut.grid().cells());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos_spiral_lut: error: %s\n", e.what());
    return 1;
  }
}
