/* Packing float texels into the stored pixel formats of KTX2 / DDS and back (writer side). */
#ifndef SS_IO_PIXEL_H
#define SS_IO_PIXEL_H

#include <stddef.h>
#include <stdint.h>

#include "splitsum/io.h"

/* Bytes per texel of a pixel format, 0 if unknown. */
size_t ss_pixel_bytes(ss_pixel_format fmt);

/* Components the format stores (4, 3 for the packed RGB formats, 2 for RG). */
int ss_pixel_components(ss_pixel_format fmt);

/* Packs n texels of `channels` floats each (1..4; missing G, B are 0, missing A is 1) into out
 * (n * ss_pixel_bytes bytes, little-endian). Values are saturated to the format's largest
 * finite value so a bright sun never turns into Inf; negatives become 0 in unsigned formats;
 * NaN becomes 0. */
void ss_pack_texels(ss_pixel_format fmt, const float *src, int channels, size_t n, unsigned char *out);

/* Unpacks n texels into RGBA floats (formats without alpha give A = 1, RG gives B = 0). */
void ss_unpack_texels(ss_pixel_format fmt, const unsigned char *src, size_t n, float *rgba);

/* n values to / from little-endian halves (round to nearest even, as ss_float_to_half): eight at
 * a time with F16C when f16c is nonzero, which only a caller that ss_have_f16c() answered 1 may
 * pass (asked once per call of the packer: CPUID traps to the hypervisor on a VM), else the
 * per-value code. */
int ss_have_f16c(void);
void ss_floats_to_halves(const float *in, unsigned char *out, size_t n, int f16c);
void ss_halves_to_floats(const unsigned char *in, float *out, size_t n, int f16c);

/* Little-endian helpers shared by the container writers and readers. */
void ss_put_u16(unsigned char *p, uint32_t v);
void ss_put_u32(unsigned char *p, uint32_t v);
void ss_put_u64(unsigned char *p, uint64_t v);
uint32_t ss_get_u16(const unsigned char *p);
uint32_t ss_get_u32(const unsigned char *p);
uint64_t ss_get_u64(const unsigned char *p);

#endif
