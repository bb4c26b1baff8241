/* splitsum/splitsum.h - the whole public API in one include.
 *
 * Pipeline: io (read an environment) -> cubemap (geometry, pyramid) -> prefilter (GGX / Charlie /
 * Lambert LD), lut (FGD tables), sh (irradiance) -> io (write KTX2 / DDS / EXR / PNG), with
 * metrics to measure a result against the exact reference. Conventions are in each header.
 */
#ifndef SPLITSUM_H
#define SPLITSUM_H

#define SPLITSUM_VERSION_MAJOR 0
#define SPLITSUM_VERSION_MINOR 1
#define SPLITSUM_VERSION_PATCH 0

#include "splitsum/cubemap.h"
#include "splitsum/engines.h"
#include "splitsum/error.h"
#include "splitsum/fastfilter.h"
#include "splitsum/gpu.h"
#include "splitsum/image.h"
#include "splitsum/io.h"
#include "splitsum/lookup.h"
#include "splitsum/lut.h"
#include "splitsum/metrics.h"
#include "splitsum/parallel.h"
#include "splitsum/prefilter.h"
#include "splitsum/render.h"
#include "splitsum/sh.h"

#endif
