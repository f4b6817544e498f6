/* A C program on Strand's C API (strand.h): lists the devices, then runs
 * Frangi vesselness over a few generated 128x96 8-bit frames with a bright
 * horizontal line, two frames in flight, on the cpu backend (or the backend
 * named by the first argument: cpu, vulkan, opencl). Prints the mean
 * vesselness on the line and next to it; exits 1 unless the line stands out.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <strand.h>

enum { WIDTH = 128, HEIGHT = 96, LINE_ROW = 48, FRAMES = 4 };

/* Every strand_* call returns a status; on failure, say which call and why. */
#define TRY(call)                                                                                        \
  do {                                                                                                   \
    strand_status status_ = (call);                                                                      \
    if (status_ != STRAND_OK) {                                                                          \
      fprintf(stderr, "%s failed: %s: %s\n", #call, strand_status_string(status_), strand_last_error()); \
      exit(1);                                                                                           \
    }                                                                                                    \
  } while (0)

static double meanOfRow(const strand_port_image* image, int y) {
  const float* row = (const float*)((const char*)image->data + (size_t)y * image->stride_bytes);
  double sum = 0.0;
  for (int x = 0; x < image->width; ++x) sum += row[x];
  return sum / image->width;
}

int main(int argc, char** argv) {
  strand_backend_kind kind = STRAND_BACKEND_CPU;
  if (argc > 1 && strcmp(argv[1], "vulkan") == 0) kind = STRAND_BACKEND_VULKAN;
  if (argc > 1 && strcmp(argv[1], "opencl") == 0) kind = STRAND_BACKEND_OPENCL;
  printf("strand %s\n", strand_version());

  size_t count = 0;
  TRY(strand_device_count(kind, &count));
  for (size_t i = 0; i < count; ++i) {
    strand_device_info info;
    TRY(strand_device_info_get(kind, i, &info));
    printf("%s #%zu: %s (%s)\n", strand_backend_name(kind), i, info.name, info.api);
  }

  strand_device* device = NULL;
  TRY(strand_device_create(kind, 0, &device));

  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = WIDTH;
  options.height = HEIGHT;
  options.frames_in_flight = 2;
  options.readback[0] = "vesselness";
  options.readback_count = 1;
  strand_pipeline* pipeline = NULL;
  TRY(strand_pipeline_create(device, &options, &pipeline));

  strand_frangi_params frangi = strand_frangi_params_default();
  frangi.sigmas[0] = 1.5f;
  frangi.sigmas[1] = 3.0f;
  frangi.sigma_count = 2;
  strand_stage* stage = NULL;
  TRY(strand_stage_create_frangi(&frangi, &stage));
  TRY(strand_pipeline_add_stage(pipeline, stage)); /* the pipeline owns it now */

  /* 8-bit grey rows with 16 bytes of padding each: the stride says so. */
  const size_t stride = WIDTH + 16;
  unsigned char* pixels = malloc(stride * HEIGHT);
  if (!pixels) return 1;
  for (int y = 0; y < HEIGHT; ++y)
    memset(pixels + (size_t)y * stride, abs(y - LINE_ROW) <= 1 ? 230 : 25, stride);
  strand_image_view frame = {.data = pixels,
                             .width = WIDTH,
                             .height = HEIGHT,
                             .type = STRAND_PIXEL_U8,
                             .layout = STRAND_LAYOUT_GREY,
                             .stride_bytes = stride};

  /* Keep two frames in flight: submit frame t+1 before collecting frame t. */
  uint64_t pending = 0;
  double onLine = 0.0, offLine = 0.0;
  TRY(strand_pipeline_submit(pipeline, &frame, &pending));
  for (int t = 0; t < FRAMES; ++t) {
    uint64_t next = 0;
    if (t + 1 < FRAMES) TRY(strand_pipeline_submit(pipeline, &frame, &next));
    strand_frame_result* result = NULL;
    TRY(strand_pipeline_wait(pipeline, pending, &result));
    strand_port_image v;
    TRY(strand_frame_result_find_port(result, "vesselness", &v));
    double latency = 0.0;
    TRY(strand_frame_result_latency_ms(result, &latency));
    onLine = meanOfRow(&v, LINE_ROW);
    offLine = meanOfRow(&v, LINE_ROW + 12);
    printf("frame %d: mean V on the line %.4g, beside it %.4g, latency %.2f ms\n", t, onLine, offLine,
           latency);
    TRY(strand_frame_result_destroy(result)); /* v.data is freed with it */
    pending = next;
  }

  TRY(strand_pipeline_destroy(pipeline));
  TRY(strand_device_destroy(device));
  free(pixels);
  return onLine > 10.0 * offLine && onLine > 0.0 ? 0 : 1;
}
