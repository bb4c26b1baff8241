/* The fitted lookup tables, one, two and four taps (layouts in splitsum/lookup.h). lookup_table.c is written by
 * tools/fit_lookup.c and regenerates bit for bit (tests/test_lookup.c). Internal header. */
#ifndef SS_LOOKUP_TABLE_H
#define SS_LOOKUP_TABLE_H

#include "splitsum/lookup.h"

extern const float ss_lookup_table_data[SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];
extern const float ss_lookup_table2_data[3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];
extern const float ss_lookup_table4_data[3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];
/* the same three, fitted for the low-band correction (lookup_table_lb.c, fit_lookup --low-band) */
extern const float ss_lookup_table_lb_data[SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];
extern const float ss_lookup_table2_lb_data[3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];
extern const float ss_lookup_table4_lb_data[3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];

/* the Lambert blend weights of the low-band tables (lookup_lambert_lb.c, fit_lookup --lambert-weight) */
extern const float ss_lookup_lambert_lb_data[SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4];

/* The 1-, 2- or 4-tap table (any other count: 1), plain or fitted for the low-band correction. */
const float *ss_lookup_table_of(int taps, int low_band);

#endif
