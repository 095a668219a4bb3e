// Reads PNGs for the shell tests of the 3D view (cairo):
//   png_probe stats FILE       prints "WIDTH HEIGHT VARIANCE" (all channels)
//   png_probe differ A B       prints the share of pixels differing by > 30 in a channel
#include <cairo.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cstdint>
#include <initializer_list>

namespace {

cairo_surface_t* load(const char* path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    std::fprintf(stderr, "png_probe: %s: %s\n", path, cairo_status_to_string(cairo_surface_status(s)));
    std::exit(2);
  }
  return s;
}

uint32_t pixel(cairo_surface_t* s, int x, int y) {
  const unsigned char* row = cairo_image_surface_get_data(s) + y * cairo_image_surface_get_stride(s);
  return reinterpret_cast<const uint32_t*>(row)[x];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "stats") == 0) {
    cairo_surface_t* s = load(argv[2]);
    const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    double sum = 0, sum2 = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int shift : {0, 8, 16}) {
          const double v = (pixel(s, x, y) >> shift) & 0xff;
          sum += v, sum2 += v * v;
        }
    const double n = 3.0 * w * h;
    std::printf("%d %d %.1f\n", w, h, sum2 / n - (sum / n) * (sum / n));
    return 0;
  }
  if (argc == 4 && std::strcmp(argv[1], "differ") == 0) {
    cairo_surface_t* a = load(argv[2]);
    cairo_surface_t* b = load(argv[3]);
    const int w = cairo_image_surface_get_width(a), h = cairo_image_surface_get_height(a);
    if (w != cairo_image_surface_get_width(b) || h != cairo_image_surface_get_height(b)) {
      std::printf("1.0\n");
      return 0;
    }
    long n = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int shift : {0, 8, 16})
          if (std::abs(int((pixel(a, x, y) >> shift) & 0xff) - int((pixel(b, x, y) >> shift) & 0xff)) > 30) {
            ++n;
            break;
          }
    std::printf("%.4f\n", double(n) / (double(w) * h));
    return 0;
  }
  std::fprintf(stderr, "usage: png_probe stats FILE | png_probe differ A B\n");
  return 2;
}
