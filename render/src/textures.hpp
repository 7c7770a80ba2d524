#pragma once
// Deterministic procedural textures (private): a square 8-bit grey image that tiles (its noise
// lattice wraps), made from a seed alone — the same seed gives the same texels everywhere.
#include <cstdint>
#include <vector>

namespace trackgrasp::render::detail {

struct GreyTexture {
  int size = 0;                      // size x size texels
  std::vector<std::uint8_t> texels;  // row-major
};

/// Wooden table top: planks along one axis (each its own shade, dark seams) under fractal
/// value noise at 4 scales, so that intensity gradients exist everywhere at every scale a
/// camera sees (DESIGN §5). Mean ≈ 165 of 255.
GreyTexture table_texture(std::uint32_t seed, int size = 256);

/// The locomotive's livery: riveted panels (dark seams every 1/4 of the tile, rivet dots) over
/// fine noise. Mean ≈ 190 of 255.
GreyTexture train_texture(std::uint32_t seed, int size = 256);

}  // namespace trackgrasp::render::detail
