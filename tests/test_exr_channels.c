/* EXR channel order survives a round trip for every channel count and pixel type. OpenEXRCore
 * 3.1's interleaved 4-channel half path once returned RGBA as ABGR (src/io/read_exr.c). */
#include <math.h>

#include "io/formats.h"
#include "testutil.h"

int main(void)
{
    const ss_pixel_format pixels[] = {SS_PIXEL_RGBA16F, SS_PIXEL_RGBA32F};
    for (int nc = 1; nc <= 4; nc++)
        for (int p = 0; p < 2; p++) {
            ss_image img, back;
            ss_error err;
            CHECK(ss_image_alloc(&img, 13, 7, nc, &err) == SS_OK);
            for (int i = 0; i < 13 * 7; i++)
                for (int c = 0; c < nc; c++)
                    img.data[i * nc + c] = (float)(c + 1) + 0.01f * (float)i;
            ss_save_options so;
            ss_save_options_default(&so);
            so.pixel = pixels[p];
            char path[1024];
            test_tmp_path("exr_channels.exr", path, sizeof path);
            CHECK(ss_write_exr(path, &img, &so, &err) == SS_OK);
            if (ss_read_exr(path, NULL, &back, &err) != SS_OK) {
                CHECK_MSG(0, "read back: %s", err.message);
                ss_image_free(&img);
                continue;
            }
            double worst = 0;
            for (int i = 0; i < 13 * 7; i++)
                for (int c = 0; c < 4; c++) {
                    /* one channel is grey (Y into R, G, B); RGB without alpha reads A = 1 */
                    double want = nc == 1 ? (c < 3 ? img.data[i] : 1.0)
                                          : c < nc ? img.data[i * nc + c] : (c == 3 ? 1.0 : 0.0);
                    if (nc == 2 && c == 2)
                        want = 0.0;
                    double e = fabs(back.data[i * 4 + c] - want) / fmax(1.0, fabs(want));
                    if (e > worst)
                        worst = e;
                }
            CHECK_MSG(worst < (p == 0 ? 1e-3 : 1e-7), "%d channels, %s: worst relative error %g", nc,
                      p == 0 ? "half" : "float", worst);
            ss_image_free(&back);
            ss_image_free(&img);
        }
    return test_finish("test_exr_channels");
}
