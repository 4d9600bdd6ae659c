#include "core/png_io.h"

#include <fmt/format.h>
#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstdio>

#include "core/atomic_file.h"

namespace umbra {

namespace {

using Rgb = std::array<double, 3>;

// Polynomial fits of matplotlib's viridis and inferno (Matt Zucker's 6th-order approximations of the
// perceptually uniform maps of van der Walt & Smith), evaluated by Horner's rule.
Rgb Polynomial(const double (&c)[7][3], double t) {
  Rgb out;
  for (int k = 0; k < 3; ++k) {
    double v = c[6][k];
    for (int i = 5; i >= 0; --i) v = v * t + c[i][k];
    out[k] = std::clamp(v, 0.0, 1.0);
  }
  return out;
}

constexpr double kViridis[7][3] = {{0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
                                   {0.1050930431085774, 1.404613529898575, 1.384590162594685},
                                   {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
                                   {-4.634230498983486, -5.799100973351585, -19.33244095627987},
                                   {6.228269936347081, 14.17993336680509, 56.69055260068105},
                                   {4.776384997670288, -13.74514537774601, -65.35303263337234},
                                   {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
constexpr double kInferno[7][3] = {{0.0002189403691192265, 0.001651004631001012, -0.01948089843709184},
                                   {0.1065134194856116, 0.5639564367884091, 3.932712388889277},
                                   {11.60249308247187, -3.972853965665698, -15.9423941062914},
                                   {-41.70399613139459, 17.43639888205313, 44.35414519872813},
                                   {77.162935699427, -33.40235894210092, -81.80730925738993},
                                   {-71.31942824499214, 32.62606426397723, 73.20951985803202},
                                   {25.13112622477341, -12.24266895238567, -23.07032500287172}};

// Moreland's diverging cool-warm map (2009), sampled at nine points and interpolated linearly.
Rgb CoolWarm(double t) {
  static constexpr double kPoints[9][3] = {{59, 76, 192},   {98, 130, 234},  {141, 176, 254},
                                           {184, 208, 249}, {221, 221, 221}, {245, 196, 173},
                                           {244, 154, 123}, {222, 96, 77},   {180, 4, 38}};
  const double s = std::clamp(t, 0.0, 1.0) * 8.0;
  const int i = std::min(7, static_cast<int>(s));
  const double f = s - i;
  Rgb out;
  for (int k = 0; k < 3; ++k) out[k] = ((1 - f) * kPoints[i][k] + f * kPoints[i + 1][k]) / 255.0;
  return out;
}

Rgb MapColour(Colormap map, double t) {
  t = std::clamp(t, 0.0, 1.0);
  switch (map) {
    case Colormap::kGray:
      return {t, t, t};
    case Colormap::kViridis:
      return Polynomial(kViridis, t);
    case Colormap::kInferno:
      return Polynomial(kInferno, t);
    case Colormap::kCoolWarm:
      return CoolWarm(t);
  }
  return {t, t, t};
}

// Pixels with no value (NaN): a neutral blue-grey that none of the maps produce at mid range.
constexpr std::uint8_t kNanColour[3] = {112, 112, 128};

std::uint8_t ToByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

struct PngWriteContext {
  std::jmp_buf jump;
  std::string message;
};

void PngError(png_structp png, png_const_charp message) {
  auto* ctx = static_cast<PngWriteContext*>(png_get_error_ptr(png));
  ctx->message = message ? message : "libpng error";
  std::longjmp(ctx->jump, 1);
}
void PngWarning(png_structp, png_const_charp) {}

// Writes with libpng; plain C data only between setjmp and the end (no destructors are skipped).
Status WriteRgbFile(const std::string& path, const std::string& tmp, int width, int height,
                    const std::uint8_t* rgb) {
  std::FILE* fp = std::fopen(tmp.c_str(), "wb");
  if (!fp) return IoError(path + ": cannot create file");
  PngWriteContext ctx;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, PngError, PngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, nullptr);
    std::fclose(fp);
    return InternalError(path + ": cannot initialise libpng");
  }
  if (setjmp(ctx.jump)) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    return IoError(path + ": PNG write failed: " + ctx.message);
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb + static_cast<size_t>(y) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0) return IoError(path + ": write failed (disk full?)");
  return Status::Ok();
}

}  // namespace

Rgb8 ColormapRgb(Colormap map, double t) {
  const Rgb c = MapColour(map, t);
  return {ToByte(c[0]), ToByte(c[1]), ToByte(c[2])};
}
Rgb8 NanRgb() { return {kNanColour[0], kNanColour[1], kNanColour[2]}; }

Status WritePngRgb(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  if (width <= 0 || height <= 0)
    return InvalidArgumentError(fmt::format("{}: image size {}x{} must be positive", path, width, height));
  if (rgb.size() != static_cast<size_t>(width) * height * 3)
    return InvalidArgumentError(fmt::format("{}: {} bytes for a {}x{} RGB image (expected {})", path,
                                            rgb.size(), width, height,
                                            static_cast<size_t>(width) * height * 3));
  return WriteFileAtomically(
      path, [&](const std::string& tmp) { return WriteRgbFile(path, tmp, width, height, rgb.data()); });
}

}  // namespace umbra
