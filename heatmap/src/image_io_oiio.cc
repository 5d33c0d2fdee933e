// The OpenImageIO side of the heat-map exports, built as a module of its own (see image_io.h).
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "image_io.h"

namespace OIIO = OIIO_NAMESPACE;

namespace regard::heatmap::detail {
namespace {

// "coolwarm": Moreland's diverging map (blue, grey, red), for differences around 0.5; sRGB knots.
constexpr float kCoolWarm[] = {0.230f, 0.299f, 0.754f, 0.552f, 0.690f, 0.996f, 0.865f, 0.865f,
                               0.865f, 0.956f, 0.604f, 0.486f, 0.706f, 0.016f, 0.150f};

class OiioImageIo final : public ImageIo {
 public:
  std::string WriteExr(const std::string& path, int res, const std::vector<float>& values,
                       const std::map<std::string, std::string>& metadata) override {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return "cannot write an image here (" + OIIO::geterror() + ")";
    OIIO::ImageSpec spec(res, res, 1, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"Y"};
    spec.attribute("compression", "zip");
    // No write time (OpenImageIO stamps one unless DateTime is set empty): the same texture gives
    // the same bytes, so that two runs' outputs compare by their hashes (docs/cluster.md).
    spec.attribute("DateTime", "");
    for (const auto& [k, v] : metadata) spec.attribute("regard:" + k, v);
    if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, values.data()) || !out->close())
      return out->geterror();
    return "";
  }

  std::string ReadExr(const std::string& path, int* res, std::vector<float>* values,
                      std::map<std::string, std::string>* metadata) override {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return "cannot read the image (" + OIIO::geterror() + ")";
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels != 1 || spec.width != spec.height)
      return "expected a square single-channel attention image, found " + std::to_string(spec.width) + " x " +
             std::to_string(spec.height) + " with " + std::to_string(spec.nchannels) + " channels";
    *res = spec.width;
    values->resize(static_cast<std::size_t>(spec.width) * spec.height);
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, values->data())) return in->geterror();
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
      const std::string name = p.name().string();
      if (name.rfind("regard:", 0) == 0) (*metadata)[name.substr(7)] = p.get_string();
    }
    return "";
  }

  std::string WriteColouredPng(const std::string& path, int res, const std::vector<float>& unit,
                               const std::vector<float>& alpha, const std::string& colormap, bool premultiply,
                               const std::map<std::string, std::string>& text) override {
    OIIO::ImageBuf norm(OIIO::ImageSpec(res, res, 1, OIIO::TypeDesc::FLOAT));
    norm.set_pixels(norm.roi(), OIIO::TypeDesc::FLOAT, unit.data());
    // OpenImageIO's named maps give linear values, PNG (and glTF's colour textures) hold sRGB:
    // encode them, or every colour shows darker than the map (viridis' middle as a dark teal).
    // Moreland's knots are sRGB already.
    const bool srgb_knots = colormap == "coolwarm";
    OIIO::ImageBuf rgb = srgb_knots ? OIIO::ImageBufAlgo::color_map(norm, 0, 5, 3, kCoolWarm)
                                    : OIIO::ImageBufAlgo::color_map(norm, 0, colormap);
    if (rgb.has_error()) return "colour map: " + rgb.geterror();
    OIIO::ImageBuf a(OIIO::ImageSpec(res, res, 1, OIIO::TypeDesc::FLOAT));
    a.set_pixels(a.roi(), OIIO::TypeDesc::FLOAT, alpha.data());
    auto encode = [&](const OIIO::ImageBuf& linear) {
      return srgb_knots ? linear : OIIO::ImageBufAlgo::colorconvert(linear, "linear", "sRGB");
    };
    if (premultiply) {  // the product in linear light, then encoded
      if (srgb_knots) rgb = OIIO::ImageBufAlgo::colorconvert(rgb, "sRGB", "linear");
      OIIO::ImageBuf glow = OIIO::ImageBufAlgo::colorconvert(
          OIIO::ImageBufAlgo::mul(rgb, OIIO::ImageBufAlgo::channels(a, 3, {0, 0, 0})), "linear", "sRGB");
      if (glow.has_error()) return "colour conversion: " + glow.geterror();
      for (const auto& [k, v] : text) glow.specmod().attribute("regard:" + k, v);
      if (!glow.write(path, OIIO::TypeDesc::UINT8)) return glow.geterror();
      return "";
    }
    rgb = encode(rgb);
    if (rgb.has_error()) return "colour conversion: " + rgb.geterror();
    OIIO::ImageBuf rgba = OIIO::ImageBufAlgo::channel_append(rgb, a);
    rgba.specmod().channelnames = {"R", "G", "B", "A"};
    rgba.specmod().alpha_channel = 3;
    // The colours are not multiplied by alpha: say so, or the PNG writer divides them by it (and
    // faint texels turn white).
    rgba.specmod().attribute("oiio:UnassociatedAlpha", 1);
    for (const auto& [k, v] : text) rgba.specmod().attribute("regard:" + k, v);
    if (!rgba.write(path, OIIO::TypeDesc::UINT8)) return rgba.geterror();
    return "";
  }

  std::string ColormapTable(const std::string& colormap, int n, std::vector<float>* rgb) override {
    if (n < 2) return "a colour table needs at least 2 entries";
    OIIO::ImageBuf ramp(OIIO::ImageSpec(n, 1, 1, OIIO::TypeDesc::FLOAT));
    std::vector<float> u(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      u[static_cast<std::size_t>(i)] = static_cast<float>(i) / static_cast<float>(n - 1);
    ramp.set_pixels(ramp.roi(), OIIO::TypeDesc::FLOAT, u.data());
    OIIO::ImageBuf c = colormap == "coolwarm"
                           ? OIIO::ImageBufAlgo::colorconvert(
                                 OIIO::ImageBufAlgo::color_map(ramp, 0, 5, 3, kCoolWarm), "sRGB", "linear")
                           : OIIO::ImageBufAlgo::color_map(ramp, 0, colormap);
    if (c.has_error()) return "colour map: " + c.geterror();
    rgb->resize(3 * static_cast<std::size_t>(n));
    if (!c.get_pixels(c.roi(), OIIO::TypeDesc::FLOAT, rgb->data())) return c.geterror();
    return "";
  }

  std::string WriteRgbaPng(const std::string& path, int width, int height,
                           const std::vector<unsigned char>& rgba) override {
    OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return "cannot write an image here (" + OIIO::geterror() + ")";
    if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgba.data()) || !out->close())
      return out->geterror();
    return "";
  }

  std::string ReadRgbaPng(const std::string& path, int* width, int* height,
                          std::vector<unsigned char>* rgba) override {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return "cannot read the image (" + OIIO::geterror() + ")";
    const OIIO::ImageSpec& spec = in->spec();
    *width = spec.width, *height = spec.height;
    std::vector<unsigned char> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data())) return in->geterror();
    const int nc = spec.nchannels;
    rgba->assign(static_cast<std::size_t>(spec.width) * spec.height * 4, 255);
    for (std::size_t i = 0; i < static_cast<std::size_t>(spec.width) * spec.height; ++i)
      for (int c = 0; c < 4; ++c)
        if (c < 3 || nc == 4 || nc == 2)
          (*rgba)[4 * i + c] = px[i * nc + (nc < 3 ? (c < 3 ? 0 : 1) : (c < nc ? c : 0))];
    return "";
  }

  std::string DrawText(int width, int height, std::vector<unsigned char>* rgba, int x, int y,
                       const std::string& text, int size, const float rgb[3]) override {
    OIIO::ImageBuf buf(OIIO::ImageSpec(width, height, 4, OIIO::TypeDesc::UINT8), rgba->data());
    const float colour[4] = {rgb[0], rgb[1], rgb[2], 1.0f};
    if (!OIIO::ImageBufAlgo::render_text(buf, x, y, text, size, kFont, colour))
      return "text: " + buf.geterror();
    return "";
  }

  std::string TextWidth(const std::string& text, int size, int* width) override {
    const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, size, kFont);
    if (!r.defined())
      return "text: the font " + std::string(kFont) + " was not found (Debian: fonts-dejavu-core)";
    *width = r.width();
    return "";
  }

 private:
  static constexpr const char* kFont = "DejaVuSans";
};

}  // namespace
}  // namespace regard::heatmap::detail

extern "C" regard::heatmap::detail::ImageIo* regard_image_io() {
  // Callers write several files side by side, one per thread; OpenImageIO's and OpenEXR's own thread
  // pools would only add threads (and keep them alive at exit, where leak checkers stop the world).
  static const bool single = [] {
    OIIO::attribute("threads", 1);
    OIIO::attribute("exr_threads", -1);
    return true;
  }();
  (void)single;
  static regard::heatmap::detail::OiioImageIo io;
  return &io;
}
