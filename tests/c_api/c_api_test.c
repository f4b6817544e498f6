/* The C API (bindings/c/include/strand.h) from a C program: device listing,
 * Frangi, blur and flow pipelines on every backend present, and the error
 * paths (bad parameter, missing backend, NULL and destroyed handles, a
 * wrong-size frame). Compiled as C99; prints "N passed, M failed" and exits
 * non-zero on any failure. */
#define _POSIX_C_SOURCE 200809L /* pthreads under -std=c99 */

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "strand.h"

static int passed = 0;
static int failed = 0;

#define CHECK(cond)                                                                              \
  do {                                                                                           \
    if (cond) {                                                                                  \
      ++passed;                                                                                  \
    } else {                                                                                     \
      ++failed;                                                                                  \
      fprintf(stderr, "%s:%d: CHECK(%s) failed (last error: '%s')\n", __FILE__, __LINE__, #cond, \
              strand_last_error());                                                              \
    }                                                                                            \
  } while (0)

#define CHECK_STATUS(call, expected)                                                                     \
  do {                                                                                                   \
    strand_status got_ = (call);                                                                         \
    if (got_ == (expected)) {                                                                            \
      ++passed;                                                                                          \
    } else {                                                                                             \
      ++failed;                                                                                          \
      fprintf(stderr, "%s:%d: %s returned '%s', expected '%s' (last error: '%s')\n", __FILE__, __LINE__, \
              #call, strand_status_string(got_), strand_status_string(expected), strand_last_error());   \
    }                                                                                                    \
  } while (0)

#define CHECK_OK(call) CHECK_STATUS(call, STRAND_OK)

/* The last error names the problem: it contains `word`. */
#define CHECK_ERROR_MENTIONS(word)                                                          \
  do {                                                                                      \
    if (strstr(strand_last_error(), (word))) {                                              \
      ++passed;                                                                             \
    } else {                                                                                \
      ++failed;                                                                             \
      fprintf(stderr, "%s:%d: last error '%s' does not mention '%s'\n", __FILE__, __LINE__, \
              strand_last_error(), (word));                                                 \
    }                                                                                       \
  } while (0)

enum { W = 128, H = 96, PAD = 37 };

/* Frangi vesselness of a GPU backend against the cpu one:
 * max |V - V_cpu| / max |V_cpu|. The same value as
 * strand::eval::tolerance::kFrangiVesselness in
 * host/eval/include/strand/eval/tolerances.hpp (C cannot include it). */
static const double kFrangiVesselnessTolerance = 1e-6;

/* A dark frame with a bright Gaussian-profile ridge along row 48 and one
 * along column 40, 8-bit grey, rows `stride` bytes apart; the padding bytes
 * are 255 so that reading them would change the result. */
static void makeRidgeFrame(unsigned char* data, size_t stride) {
  for (int y = 0; y < H; ++y) {
    for (size_t x = 0; x < stride; ++x) data[(size_t)y * stride + x] = 255;
    for (int x = 0; x < W; ++x) {
      const double dy = y - 48.0;
      const double dx = x - 40.0;
      double v = 20.0 + 200.0 * exp(-dy * dy / 8.0);
      const double v2 = 20.0 + 200.0 * exp(-dx * dx / 8.0);
      if (v2 > v) v = v2;
      data[(size_t)y * stride + (size_t)x] = (unsigned char)lround(v);
    }
  }
}

static strand_image_view viewOf(const void* data, int width, int height, strand_pixel_type type,
                                size_t stride) {
  strand_image_view v;
  v.data = data;
  v.width = width;
  v.height = height;
  v.type = type;
  v.layout = STRAND_LAYOUT_GREY;
  v.stride_bytes = stride;
  return v;
}

static void testVersionAndStatus(void) {
  int major = -1, minor = -1, patch = -1;
  char expected[64];
  CHECK_OK(strand_version_numbers(&major, &minor, &patch));
  snprintf(expected, sizeof expected, "%d.%d.%d", major, minor, patch);
  CHECK(strcmp(strand_version(), expected) == 0);
  CHECK(major >= 0 && minor >= 0 && patch >= 0);
  CHECK_OK(strand_version_numbers(NULL, NULL, NULL));

  CHECK(strcmp(strand_status_string(STRAND_OK), "ok") == 0);
  CHECK(strcmp(strand_status_string(STRAND_ERROR_INVALID_HANDLE), "invalid handle") == 0);
  CHECK(strcmp(strand_status_string((strand_status)999), "unknown status") == 0);
  for (int a = STRAND_OK; a <= STRAND_ERROR_UNKNOWN; ++a) {
    for (int b = a + 1; b <= STRAND_ERROR_UNKNOWN; ++b) {
      CHECK(strcmp(strand_status_string((strand_status)a), strand_status_string((strand_status)b)) != 0);
    }
  }
}

static void testDeviceListing(void) {
  const strand_backend_kind kinds[] = {STRAND_BACKEND_CPU, STRAND_BACKEND_VULKAN, STRAND_BACKEND_OPENCL};
  for (size_t k = 0; k < 3; ++k) {
    size_t count = 99;
    CHECK_OK(strand_device_count(kinds[k], &count));
    printf("%s: %zu device(s)\n", strand_backend_name(kinds[k]), count);
    for (size_t i = 0; i < count; ++i) {
      strand_device_info info;
      memset(&info, 0, sizeof info);
      CHECK_OK(strand_device_info_get(kinds[k], i, &info));
      CHECK(info.backend == kinds[k]);
      CHECK(info.index == (int32_t)i);
      CHECK(strlen(info.name) > 0);
      printf("  #%zu %s | %s | %s | subgroup %u fp16 %d fp64 %d float atomics %d\n", i, info.name,
             info.driver, info.api, info.subgroup_size, info.fp16, info.fp64, info.float_atomics);
    }
    /* One past the end is a missing device. */
    strand_device_info info;
    CHECK_STATUS(strand_device_info_get(kinds[k], count, &info), STRAND_ERROR_BACKEND_UNAVAILABLE);
    CHECK_ERROR_MENTIONS("no device");
  }
  size_t cpuCount = 0;
  CHECK_OK(strand_device_count(STRAND_BACKEND_CPU, &cpuCount));
  CHECK(cpuCount == 1);
  CHECK(strcmp(strand_backend_name(STRAND_BACKEND_OPENCL), "opencl") == 0);
  CHECK_STATUS(strand_device_count(STRAND_BACKEND_CPU, NULL), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("count");
  CHECK_STATUS(strand_device_count((strand_backend_kind)7, &cpuCount), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("backend kind");

  /* A missing backend: an index out of range, so that no device opens. */
  strand_device* device = NULL;
  CHECK_STATUS(strand_device_create(STRAND_BACKEND_CPU, 5, &device), STRAND_ERROR_BACKEND_UNAVAILABLE);
  CHECK_ERROR_MENTIONS("#5");
  CHECK(device == NULL);
  CHECK_STATUS(strand_device_create(STRAND_BACKEND_VULKAN, 1000, &device), STRAND_ERROR_BACKEND_UNAVAILABLE);
  CHECK(device == NULL);

  CHECK_OK(strand_device_create(STRAND_BACKEND_CPU, 0, &device));
  CHECK(strcmp(strand_last_error(), "") == 0); /* a success clears it */
  strand_device_info info;
  CHECK_OK(strand_device_get_info(device, &info));
  CHECK(info.backend == STRAND_BACKEND_CPU);
  CHECK_OK(strand_device_destroy(device));
  /* Use after destroy, and a second destroy. */
  CHECK_STATUS(strand_device_get_info(device, &info), STRAND_ERROR_INVALID_HANDLE);
  CHECK_ERROR_MENTIONS("device");
  CHECK_STATUS(strand_device_destroy(device), STRAND_ERROR_INVALID_HANDLE);
  CHECK_STATUS(strand_device_get_info(NULL, &info), STRAND_ERROR_NULL_HANDLE);
  CHECK_OK(strand_device_destroy(NULL));
}

static void testStageErrors(void) {
  strand_stage* stage = NULL;
  strand_frangi_params fp = strand_frangi_params_default();
  CHECK(fp.sigma_count == 1 && fp.sigmas[0] == 2.0f && fp.beta == 0.5f && fp.c == 15.0f);
  CHECK(fp.polarity == STRAND_POLARITY_BRIGHT);

  fp.sigmas[0] = -1.0f; /* a bad parameter */
  CHECK_STATUS(strand_stage_create_frangi(&fp, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("sigma");
  CHECK(stage == NULL);

  fp = strand_frangi_params_default();
  fp.sigma_count = 0;
  CHECK_STATUS(strand_stage_create_frangi(&fp, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("sigma_count");

  fp = strand_frangi_params_default();
  fp.polarity = (strand_polarity)5;
  CHECK_STATUS(strand_stage_create_frangi(&fp, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("polarity");

  /* A struct that did not come from its initialiser. */
  strand_frangi_params raw;
  memset(&raw, 0, sizeof raw);
  CHECK_STATUS(strand_stage_create_frangi(&raw, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("strand_frangi_params_default");
  CHECK_STATUS(strand_stage_create_frangi(NULL, &stage), STRAND_ERROR_INVALID_ARGUMENT);

  strand_blur_params bp = strand_blur_params_default();
  CHECK(bp.sigma == 1.5f && bp.mode == STRAND_BLUR_SIGN);
  bp.sigma = 0.0f;
  CHECK_STATUS(strand_stage_create_directional_blur(&bp, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("sigma");

  strand_flow_params flp = strand_flow_params_default();
  flp.eta = 1.5f;
  CHECK_STATUS(strand_stage_create_optical_flow(&flp, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("eta");

  fp = strand_frangi_params_default();
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  const char* name = NULL;
  CHECK_OK(strand_stage_name(stage, &name));
  CHECK(name && strcmp(name, "frangi") == 0);
  CHECK_OK(strand_stage_destroy(stage));
  CHECK_STATUS(strand_stage_name(stage, &name), STRAND_ERROR_INVALID_HANDLE);
  CHECK_STATUS(strand_stage_destroy(stage), STRAND_ERROR_INVALID_HANDLE);
}

/* Runs a Frangi pipeline over the ridge frame on device `index` of a
 * backend; returns a malloc'd copy of V (W*H floats), or NULL on failure. */
static float* runFrangi(strand_backend_kind kind, size_t index) {
  strand_device* device = NULL;
  strand_pipeline* pipeline = NULL;
  strand_stage* stage = NULL;
  float* out = NULL;
  const size_t stride = W + PAD;
  unsigned char* padded = malloc(stride * H);
  unsigned char* tight = malloc((size_t)W * H);
  makeRidgeFrame(padded, stride);
  makeRidgeFrame(tight, W);

  CHECK_OK(strand_device_create(kind, index, &device));
  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = W;
  options.height = H;
  options.warmup_frames = 0;
  options.readback[0] = "vesselness";
  options.readback_count = 1;
  CHECK_OK(strand_pipeline_create(device, &options, &pipeline));
  /* The pipeline keeps the device open. */
  CHECK_OK(strand_device_destroy(device));

  strand_frangi_params fp = strand_frangi_params_default();
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  CHECK_OK(strand_pipeline_add_stage(pipeline, stage));
  /* The pipeline owns the stage now. */
  const char* name = NULL;
  CHECK_STATUS(strand_stage_name(stage, &name), STRAND_ERROR_INVALID_HANDLE);

  /* Three frames through two slots: padded stride, tight, padded. */
  strand_image_view views[3];
  views[0] = viewOf(padded, W, H, STRAND_PIXEL_U8, stride);
  views[1] = viewOf(tight, W, H, STRAND_PIXEL_U8, 0);
  views[2] = views[0];
  uint64_t ids[3] = {99, 99, 99};
  for (int i = 0; i < 3; ++i) CHECK_OK(strand_pipeline_submit(pipeline, &views[i], &ids[i]));
  CHECK(ids[0] == 0 && ids[1] == 1 && ids[2] == 2);

  strand_frame_result* results[3] = {NULL, NULL, NULL};
  for (int i = 0; i < 3; ++i) CHECK_OK(strand_pipeline_wait(pipeline, ids[i], &results[i]));
  if (results[0] && results[1] && results[2]) {
    size_t ports = 0, stages = 0;
    uint64_t id = 99;
    double latency = -1.0, ms = -1.0;
    const char* label = NULL;
    strand_port_image v, vTight, byIndex;
    CHECK_OK(strand_frame_result_frame_id(results[2], &id));
    CHECK(id == 2);
    CHECK_OK(strand_frame_result_latency_ms(results[0], &latency));
    CHECK(latency > 0.0);
    CHECK_OK(strand_frame_result_stage_count(results[0], &stages));
    /* The 8-bit view is converted on the device first, then Frangi runs. */
    CHECK(stages == 2);
    CHECK_OK(strand_frame_result_stage_time(results[0], 0, &label, &ms));
    CHECK(label && strcmp(label, "convert") == 0 && ms >= 0.0);
    CHECK_OK(strand_frame_result_stage_time(results[0], 1, &label, &ms));
    CHECK(label && strcmp(label, "frangi") == 0 && ms >= 0.0);
    CHECK_STATUS(strand_frame_result_stage_time(results[0], 2, &label, &ms), STRAND_ERROR_INVALID_ARGUMENT);
    CHECK_OK(strand_frame_result_port_count(results[0], &ports));
    CHECK(ports == 1);
    CHECK_OK(strand_frame_result_port(results[0], 0, &byIndex));
    CHECK_OK(strand_frame_result_find_port(results[0], "vesselness", &v));
    CHECK_OK(strand_frame_result_find_port(results[1], "vesselness", &vTight));
    CHECK(byIndex.data == v.data && strcmp(byIndex.name, "vesselness") == 0);
    CHECK_STATUS(strand_frame_result_find_port(results[0], "direction", &v), STRAND_ERROR_INVALID_ARGUMENT);
    CHECK_ERROR_MENTIONS("direction");
    CHECK_STATUS(strand_frame_result_port(results[0], 1, &byIndex), STRAND_ERROR_INVALID_ARGUMENT);
    CHECK_OK(strand_frame_result_find_port(results[0], "vesselness", &v));
    CHECK(v.width == W && v.height == H && v.channels == 1 && v.stride_bytes == W * sizeof(float));

    /* The padded and the tight frame give the same V: the stride is used
     * and the padding (255) is never read. */
    CHECK(memcmp(v.data, vTight.data, (size_t)W * H * sizeof(float)) == 0);

    /* Known property: the ridge responds, the background does not. */
    double ridge = 0.0, background = 0.0, maxV = 0.0;
    int finite = 1;
    for (int x = 60; x < 120; ++x) ridge += v.data[48 * W + x] / 60.0;
    for (int y = 5; y < 20; ++y)
      for (int x = 60; x < 120; ++x) background += v.data[y * W + x] / (15.0 * 60.0);
    for (int i = 0; i < W * H; ++i) {
      if (!isfinite(v.data[i]) || v.data[i] < 0.0f) finite = 0;
      if (v.data[i] > maxV) maxV = v.data[i];
    }
    printf("%s #%zu: ridge V %.4g, background V %.4g, max V %.4g, frangi %.3f ms\n",
           strand_backend_name(kind), index, ridge, background, maxV, ms);
    CHECK(finite);
    CHECK(ridge > 0.1 * maxV);
    CHECK(ridge > 100.0 * background + 1e-6);

    out = malloc((size_t)W * H * sizeof(float));
    memcpy(out, v.data, (size_t)W * H * sizeof(float));
  }

  /* Latency statistics: one readback path and one stage. */
  size_t count = 0;
  strand_latency_stats stats;
  CHECK_OK(strand_pipeline_latency_count(pipeline, &count));
  CHECK(count == 2);
  CHECK_OK(strand_pipeline_latency(pipeline, 0, &stats));
  CHECK(strcmp(stats.path, "image -> vesselness") == 0 && stats.frames == 3 && stats.median_ms > 0.0);
  CHECK_STATUS(strand_pipeline_latency(pipeline, 2, &stats), STRAND_ERROR_INVALID_ARGUMENT);

  /* Each frame's results are handed out once. */
  strand_frame_result* again = NULL;
  CHECK_STATUS(strand_pipeline_wait(pipeline, ids[0], &again), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("frame 0");
  CHECK(again == NULL);

  /* A result outlives its pipeline. */
  CHECK_OK(strand_pipeline_destroy(pipeline));
  if (results[2] && out) {
    strand_port_image v;
    CHECK_OK(strand_frame_result_find_port(results[2], "vesselness", &v));
    CHECK(memcmp(v.data, out, (size_t)W * H * sizeof(float)) == 0);
  }
  for (int i = 0; i < 3; ++i) CHECK_OK(strand_frame_result_destroy(results[i]));
  size_t ports = 0;
  CHECK_STATUS(strand_frame_result_port_count(results[0], &ports), STRAND_ERROR_INVALID_HANDLE);
  uint64_t id = 0;
  CHECK_STATUS(strand_pipeline_submit(pipeline, &views[0], &id), STRAND_ERROR_INVALID_HANDLE);
  CHECK_ERROR_MENTIONS("pipeline");
  free(padded);
  free(tight);
  return out;
}

static void testFrangiOnEveryBackend(void) {
  float* cpu = runFrangi(STRAND_BACKEND_CPU, 0);
  CHECK(cpu != NULL);
  const strand_backend_kind gpus[] = {STRAND_BACKEND_VULKAN, STRAND_BACKEND_OPENCL};
  for (size_t k = 0; k < 2; ++k) {
    size_t count = 0;
    CHECK_OK(strand_device_count(gpus[k], &count));
    if (count == 0) {
      /* A missing backend: opening its first device fails cleanly. */
      strand_device* device = NULL;
      CHECK_STATUS(strand_device_create(gpus[k], 0, &device), STRAND_ERROR_BACKEND_UNAVAILABLE);
      CHECK_ERROR_MENTIONS("not available");
      CHECK(device == NULL);
      printf("%s: no device, skipped\n", strand_backend_name(gpus[k]));
      continue;
    }
    float* gpu = runFrangi(gpus[k], 0);
    CHECK(gpu != NULL);
    if (gpu && cpu) {
      double maxCpu = 0.0, maxDiff = 0.0;
      for (int i = 0; i < W * H; ++i) {
        if (fabs(cpu[i]) > maxCpu) maxCpu = fabs(cpu[i]);
        if (fabs(gpu[i] - cpu[i]) > maxDiff) maxDiff = fabs(gpu[i] - cpu[i]);
      }
      printf("%s vs cpu: max |V - V_cpu| / max |V_cpu| = %.3g (tolerance %.0e)\n",
             strand_backend_name(gpus[k]), maxDiff / maxCpu, kFrangiVesselnessTolerance);
      CHECK(maxCpu > 0.0);
      CHECK(maxDiff / maxCpu <= kFrangiVesselnessTolerance);
    }
    free(gpu);
  }
  free(cpu);
}

static void testPipelineErrors(void) {
  strand_device* device = NULL;
  strand_pipeline* pipeline = NULL;
  strand_stage* stage = NULL;
  uint64_t id = 0;
  unsigned char frame[W * H];
  memset(frame, 0, sizeof frame);
  CHECK_OK(strand_device_create(STRAND_BACKEND_CPU, 0, &device));

  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = W;
  options.height = H;
  options.frames_in_flight = 0;
  CHECK_STATUS(strand_pipeline_create(device, &options, &pipeline), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("framesInFlight");
  options.frames_in_flight = 2;
  CHECK_STATUS(strand_pipeline_create(NULL, &options, &pipeline), STRAND_ERROR_NULL_HANDLE);
  options.readback[0] = "nope";
  options.readback_count = 1;
  CHECK_OK(strand_pipeline_create(device, &options, &pipeline));

  /* Adding a stage to a NULL pipeline still takes the stage. */
  strand_frangi_params fp = strand_frangi_params_default();
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  CHECK_STATUS(strand_pipeline_add_stage(NULL, stage), STRAND_ERROR_NULL_HANDLE);
  CHECK_STATUS(strand_stage_destroy(stage), STRAND_ERROR_INVALID_HANDLE);

  strand_image_view view = viewOf(frame, W, H, STRAND_PIXEL_U8, 0);
  CHECK_STATUS(strand_pipeline_submit(pipeline, &view, &id), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("no stages");
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  CHECK_OK(strand_pipeline_add_stage(pipeline, stage));
  /* The readback port "nope" is produced by no stage. */
  CHECK_STATUS(strand_pipeline_submit(pipeline, &view, &id), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("nope");
  CHECK_OK(strand_pipeline_destroy(pipeline));

  options.readback_count = 0;
  CHECK_OK(strand_pipeline_create(device, &options, &pipeline));
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  CHECK_OK(strand_pipeline_add_stage(pipeline, stage));

  /* A wrong-size frame. */
  strand_image_view small = viewOf(frame, 64, 48, STRAND_PIXEL_U8, 0);
  CHECK_STATUS(strand_pipeline_submit(pipeline, &small, &id), STRAND_ERROR_INVALID_IMAGE);
  CHECK_ERROR_MENTIONS("128x96");
  /* A stride shorter than a row, a NULL data pointer, an unknown type. */
  strand_image_view bad = viewOf(frame, W, H, STRAND_PIXEL_U8, W - 1);
  CHECK_STATUS(strand_pipeline_submit(pipeline, &bad, &id), STRAND_ERROR_INVALID_IMAGE);
  CHECK_ERROR_MENTIONS("stride");
  bad = viewOf(NULL, W, H, STRAND_PIXEL_U8, 0);
  CHECK_STATUS(strand_pipeline_submit(pipeline, &bad, &id), STRAND_ERROR_INVALID_IMAGE);
  CHECK_ERROR_MENTIONS("null");
  bad = viewOf(frame, W, H, (strand_pixel_type)9, 0);
  CHECK_STATUS(strand_pipeline_submit(pipeline, &bad, &id), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("pixel type");
  CHECK_STATUS(strand_pipeline_submit(pipeline, NULL, &id), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_STATUS(strand_pipeline_submit(NULL, &view, &id), STRAND_ERROR_NULL_HANDLE);
  CHECK_ERROR_MENTIONS("pipeline");

  /* Stages cannot be added once frames flow; a good frame still runs. */
  CHECK_OK(strand_pipeline_submit(pipeline, &view, &id));
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  CHECK_STATUS(strand_pipeline_add_stage(pipeline, stage), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("before the first frame");
  int ready = 0;
  for (int polls = 0; polls < 1000000 && !ready; ++polls) {
    if (strand_pipeline_ready(pipeline, id, &ready) != STRAND_OK) break;
  }
  CHECK(ready == 1);
  CHECK_STATUS(strand_pipeline_ready(pipeline, id + 5, &ready), STRAND_ERROR_INVALID_ARGUMENT);
  strand_frame_result* result = NULL;
  CHECK_OK(strand_pipeline_wait(pipeline, id, &result));
  size_t ports = 99;
  CHECK_OK(strand_frame_result_port_count(result, &ports));
  CHECK(ports == 0);
  CHECK_OK(strand_frame_result_destroy(result));
  CHECK_STATUS(strand_frame_result_destroy(result), STRAND_ERROR_INVALID_HANDLE);

  CHECK_OK(strand_pipeline_destroy(pipeline));
  CHECK_STATUS(strand_pipeline_destroy(pipeline), STRAND_ERROR_INVALID_HANDLE);
  CHECK_OK(strand_device_destroy(device));
}

/* Frangi, then the directional blur of its direction field, on the cpu. */
static void testBlurPipeline(void) {
  strand_device* device = NULL;
  strand_pipeline* pipeline = NULL;
  strand_stage* stage = NULL;
  strand_frame_result* result = NULL;
  uint64_t id = 0;
  unsigned char frame[W * H];
  makeRidgeFrame(frame, W);
  CHECK_OK(strand_device_create(STRAND_BACKEND_CPU, 0, &device));
  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = W;
  options.height = H;
  options.readback[0] = "blurred_direction";
  options.readback[1] = "direction";
  options.readback_count = 2;
  CHECK_OK(strand_pipeline_create(device, &options, &pipeline));
  strand_frangi_params fp = strand_frangi_params_default();
  CHECK_OK(strand_stage_create_frangi(&fp, &stage));
  CHECK_OK(strand_pipeline_add_stage(pipeline, stage));
  strand_blur_params bp = strand_blur_params_default();
  CHECK_OK(strand_stage_create_directional_blur(&bp, &stage));
  CHECK_OK(strand_pipeline_add_stage(pipeline, stage));
  strand_image_view view = viewOf(frame, W, H, STRAND_PIXEL_U8, 0);
  CHECK_OK(strand_pipeline_submit(pipeline, &view, &id));
  CHECK_OK(strand_pipeline_wait(pipeline, id, &result));
  strand_port_image blurred, direction;
  CHECK_OK(strand_frame_result_find_port(result, "blurred_direction", &blurred));
  CHECK_OK(strand_frame_result_find_port(result, "direction", &direction));
  CHECK(blurred.channels == 2 && blurred.stride_bytes == 2 * W * sizeof(float));
  /* Ports come in name order. */
  strand_port_image first;
  CHECK_OK(strand_frame_result_port(result, 0, &first));
  CHECK(strcmp(first.name, "blurred_direction") == 0);
  /* On the straight horizontal ridge, away from the crossing, blurring
   * keeps the field's axis: the blurred vector is parallel to the raw one. */
  const float* b = blurred.data + (48 * W + 100) * 2;
  const float* d = direction.data + (48 * W + 100) * 2;
  const double lengths = hypot(b[0], b[1]) * hypot(d[0], d[1]);
  CHECK(lengths > 0.0);
  CHECK(fabs(b[0] * d[1] - b[1] * d[0]) < 0.01 * lengths);
  size_t stages = 0;
  CHECK_OK(strand_frame_result_stage_count(result, &stages));
  CHECK(stages == 3); /* convert, frangi, directional_blur */
  CHECK_OK(strand_frame_result_destroy(result));
  CHECK_OK(strand_pipeline_destroy(pipeline));
  CHECK_OK(strand_device_destroy(device));
}

/* Optical flow between a smooth pattern and the same pattern shifted 2
 * pixels right, through two named input ports, 16-bit frames. */
static void testFlowPipeline(void) {
  enum { FW = 96, FH = 64 };
  static uint16_t previous[FW * FH], current[FW * FH];
  for (int y = 0; y < FH; ++y) {
    for (int x = 0; x < FW; ++x) {
      const double a = 0.5 + 0.25 * sin(x * 0.35) * cos(y * 0.3);
      const double b = 0.5 + 0.25 * sin((x - 2) * 0.35) * cos(y * 0.3);
      previous[y * FW + x] = (uint16_t)lround(a * 65535.0);
      current[y * FW + x] = (uint16_t)lround(b * 65535.0);
    }
  }
  strand_device* device = NULL;
  strand_pipeline* pipeline = NULL;
  strand_stage* stage = NULL;
  strand_frame_result* result = NULL;
  uint64_t id = 0;
  CHECK_OK(strand_device_create(STRAND_BACKEND_CPU, 0, &device));
  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = FW;
  options.height = FH;
  options.inputs[0] = "previous";
  options.inputs[1] = "image";
  options.input_count = 2;
  options.readback[0] = "flow";
  options.readback_count = 1;
  CHECK_OK(strand_pipeline_create(device, &options, &pipeline));
  strand_flow_params flp = strand_flow_params_default();
  CHECK_OK(strand_stage_create_optical_flow(&flp, &stage));
  CHECK_OK(strand_pipeline_add_stage(pipeline, stage));

  const char* names[2] = {"previous", "image"};
  strand_image_view views[2];
  views[0] = viewOf(previous, FW, FH, STRAND_PIXEL_U16, 0);
  views[1] = viewOf(current, FW, FH, STRAND_PIXEL_U16, 0);
  /* One view for a two-input pipeline is refused. */
  CHECK_STATUS(strand_pipeline_submit(pipeline, &views[0], &id), STRAND_ERROR_INVALID_ARGUMENT);
  CHECK_ERROR_MENTIONS("several inputs");
  CHECK_OK(strand_pipeline_submit_ports(pipeline, names, views, 2, &id));
  CHECK_OK(strand_pipeline_wait(pipeline, id, &result));
  strand_port_image flow;
  CHECK_OK(strand_frame_result_find_port(result, "flow", &flow));
  CHECK(flow.channels == 2 && flow.width == FW && flow.height == FH);
  double u = 0.0, v = 0.0;
  int n = 0;
  for (int y = 16; y < FH - 16; ++y) {
    for (int x = 16; x < FW - 16; ++x) {
      u += flow.data[(y * FW + x) * 2];
      v += flow.data[(y * FW + x) * 2 + 1];
      ++n;
    }
  }
  u /= n;
  v /= n;
  printf("flow: mean (u, v) = (%.3f, %.3f), expected (2, 0)\n", u, v);
  CHECK(fabs(u - 2.0) < 0.2);
  CHECK(fabs(v) < 0.2);
  CHECK_OK(strand_frame_result_destroy(result));
  CHECK_OK(strand_pipeline_destroy(pipeline));
  CHECK_OK(strand_device_destroy(device));
}

/* The last error is per thread: a failure on one thread leaves another's
 * message alone. And pipelines on their own devices, or on one shared
 * device, run on different threads at once, each giving the single-thread
 * result. */
typedef struct ThreadRun {
  strand_device* shared; /* a device all threads use, or NULL for one each */
  const float* expected; /* the single-thread cpu V */
  int ok;                /* 1 when every frame matched */
  char error[256];       /* this thread's last error after a bad call */
} ThreadRun;

static void* runOnThread(void* arg) {
  ThreadRun* run = (ThreadRun*)arg;
  strand_device* device = NULL;
  strand_pipeline* pipeline = NULL;
  strand_stage* stage = NULL;
  unsigned char frame[W * H];
  makeRidgeFrame(frame, W);
  run->ok = 0;
  strand_frangi_params bad = strand_frangi_params_default();
  bad.beta = -2.0f;
  if (strand_stage_create_frangi(&bad, &stage) == STRAND_OK) return NULL;
  snprintf(run->error, sizeof run->error, "%s", strand_last_error());
  if (run->shared)
    device = run->shared;
  else if (strand_device_create(STRAND_BACKEND_CPU, 0, &device) != STRAND_OK)
    return NULL;
  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = W;
  options.height = H;
  options.readback[0] = "vesselness";
  options.readback_count = 1;
  strand_frangi_params fp = strand_frangi_params_default();
  int ok = strand_pipeline_create(device, &options, &pipeline) == STRAND_OK &&
           strand_stage_create_frangi(&fp, &stage) == STRAND_OK &&
           strand_pipeline_add_stage(pipeline, stage) == STRAND_OK;
  for (int t = 0; ok && t < 4; ++t) {
    strand_image_view view = viewOf(frame, W, H, STRAND_PIXEL_U8, 0);
    uint64_t id = 0;
    strand_frame_result* result = NULL;
    strand_port_image v;
    ok = strand_pipeline_submit(pipeline, &view, &id) == STRAND_OK &&
         strand_pipeline_wait(pipeline, id, &result) == STRAND_OK &&
         strand_frame_result_find_port(result, "vesselness", &v) == STRAND_OK &&
         memcmp(v.data, run->expected, (size_t)W * H * sizeof(float)) == 0;
    strand_frame_result_destroy(result);
  }
  strand_pipeline_destroy(pipeline);
  if (!run->shared) strand_device_destroy(device);
  run->ok = ok;
  return NULL;
}

static void testThreads(void) {
  float* expected = runFrangi(STRAND_BACKEND_CPU, 0);
  CHECK(expected != NULL);
  if (!expected) return;
  strand_stage* stage = NULL;
  strand_frangi_params bad = strand_frangi_params_default();
  bad.sigmas[0] = -3.0f;
  /* The shared device first: a call that succeeds clears the last error. */
  strand_device* shared = NULL;
  CHECK_STATUS(strand_device_create(STRAND_BACKEND_CPU, 0, &shared), STRAND_OK);
  CHECK_STATUS(strand_stage_create_frangi(&bad, &stage), STRAND_ERROR_INVALID_ARGUMENT);
  char mine[256];
  snprintf(mine, sizeof mine, "%s", strand_last_error());

  for (int round = 0; round < 2; ++round) {
    ThreadRun runs[2];
    pthread_t threads[2];
    for (int i = 0; i < 2; ++i) {
      memset(&runs[i], 0, sizeof runs[i]);
      runs[i].expected = expected;
      runs[i].shared = round == 1 ? shared : NULL;
      CHECK(pthread_create(&threads[i], NULL, runOnThread, &runs[i]) == 0);
    }
    for (int i = 0; i < 2; ++i) {
      CHECK(pthread_join(threads[i], NULL) == 0);
      CHECK(runs[i].ok == 1);
      CHECK(strstr(runs[i].error, "beta") != NULL);
    }
  }
  /* This thread's message is still its own (checked before the destroy,
   * whose success clears it). */
  CHECK(strcmp(strand_last_error(), mine) == 0);
  CHECK(strstr(mine, "sigma") != NULL);
  strand_device_destroy(shared);
  free(expected);
}

int main(void) {
  testVersionAndStatus();
  testDeviceListing();
  testStageErrors();
  testFrangiOnEveryBackend();
  testPipelineErrors();
  testBlurPipeline();
  testFlowPipeline();
  testThreads();
  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
