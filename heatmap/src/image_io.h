// The image files of the heat-map exports, behind an interface that lives in a module of its own
// (libregard_image_io.so, loaded on first use): OpenImageIO and its ~270 shared libraries then load
// only when a texture is written or read, instead of adding ~0.4 s to every start of `regard`.
// Errors come back as strings ("" = ok), so the module needs nothing from regard's libraries.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace regard::heatmap::detail {

class ImageIo {
 public:
  virtual ~ImageIo() = default;
  // Single-channel float32 EXR with string attributes "regard:<key>".
  virtual std::string WriteExr(const std::string& path, int resolution, const std::vector<float>& values,
                               const std::map<std::string, std::string>& metadata) = 0;
  virtual std::string ReadExr(const std::string& path, int* resolution, std::vector<float>* values,
                              std::map<std::string, std::string>* metadata) = 0;
  // Colours `unit` (values in [0, 1]) through the named map (OpenImageIO's, or "coolwarm") into RGB and
  // writes PNG: RGBA with `alpha`, or (premultiply) RGB · alpha without an alpha channel, for an emissive
  // texture; `text` as the PNG's text chunks ("regard:<key>").
  virtual std::string WriteColouredPng(const std::string& path, int resolution,
                                       const std::vector<float>& unit, const std::vector<float>& alpha,
                                       const std::string& colormap, bool premultiply,
                                       const std::map<std::string, std::string>& text) = 0;
  // The named map sampled at n evenly spaced points of [0, 1], as linear RGB (3 · n floats): the
  // colours WriteColouredPng gives, for a renderer that colours in its shader.
  virtual std::string ColormapTable(const std::string& colormap, int n, std::vector<float>* rgb) = 0;
  // 8-bit RGBA (sRGB colour, unassociated alpha), row 0 at the top, as PNG; and read back (any PNG,
  // converted to RGBA).
  virtual std::string WriteRgbaPng(const std::string& path, int width, int height,
                                   const std::vector<unsigned char>& rgba) = 0;
  virtual std::string ReadRgbaPng(const std::string& path, int* width, int* height,
                                  std::vector<unsigned char>* rgba) = 0;
  // Writes `text` (ASCII) into 8-bit RGBA pixels (sRGB, row 0 at the top) with the left end of its
  // baseline at (x, y), `size` pixels high, in DejaVu Sans, colour rgb (0–1), blended by the
  // glyphs' cover; and the width in pixels the text takes.
  virtual std::string DrawText(int width, int height, std::vector<unsigned char>* rgba, int x, int y,
                               const std::string& text, int size, const float rgb[3]) = 0;
  virtual std::string TextWidth(const std::string& text, int size, int* width) = 0;
};

}  // namespace regard::heatmap::detail

// The module's one entry point.
extern "C" regard::heatmap::detail::ImageIo* regard_image_io();
