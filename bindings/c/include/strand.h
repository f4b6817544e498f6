/* strand.h: the C API of the Strand vision engine (C99 and later).
 *
 * Conventions, for every function below unless it says otherwise:
 * - It returns a strand_status; STRAND_OK is 0. On failure the outputs are
 *   left untouched and strand_last_error() holds the engine's message naming
 *   the problem. No C++ exception ever leaves this library.
 * - Handles are opaque pointers made by a *_create function and freed by the
 *   matching *_destroy function. *_destroy(NULL) is a no-op returning
 *   STRAND_OK. A NULL handle returns STRAND_ERROR_NULL_HANDLE; a NULL output
 *   pointer returns STRAND_ERROR_INVALID_ARGUMENT.
 * - Use after destroy: every live handle is kept in a registry, so a handle
 *   that was destroyed (or handed over to a pipeline) returns
 *   STRAND_ERROR_INVALID_HANDLE instead of crashing. Not detectable: a
 *   destroyed handle whose address the allocator has since given to a new
 *   handle of the same type (the stale pointer then names the new object),
 *   and a handle destroyed on one thread while another thread is inside a
 *   call on it.
 * - Threading: the C layer adds no rule of its own (its handle registry is
 *   locked, strand_last_error() is per thread); the engine's apply
 *   (docs/embedding.md, "Threading"). A device may be shared: pipelines
 *   made on one device may each run on their own thread at once. A
 *   pipeline, a stage and a frame result are each used by one thread at a
 *   time (a pipeline may move between threads between calls).
 * - Strings the library returns (names, messages) are owned by the library;
 *   how long each stays valid is written on its function.
 */
#ifndef STRAND_H
#define STRAND_H

#include <stddef.h>
#include <stdint.h>

#if defined(STRAND_C_BUILDING)
#define STRAND_API __attribute__((visibility("default")))
#else
#define STRAND_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- status */

typedef enum strand_status {
  STRAND_OK = 0,
  /* One code per strand::ErrorCode of the engine. */
  STRAND_ERROR_INVALID_ARGUMENT = 1,    /* bad parameter value or combination */
  STRAND_ERROR_INVALID_IMAGE = 2,       /* empty, wrong type or size, bad stride */
  STRAND_ERROR_BACKEND_UNAVAILABLE = 3, /* backend or device not present */
  STRAND_ERROR_DEVICE_FAILURE = 4,      /* a driver call failed */
  STRAND_ERROR_COMPILE_FAILURE = 5,     /* shader or kernel did not build */
  STRAND_ERROR_IO = 6,                  /* unreadable input, unwritable output */
  STRAND_ERROR_INTERNAL = 7,            /* a bug: an engine invariant did not hold */
  /* The C boundary's own codes. */
  STRAND_ERROR_NULL_HANDLE = 8,    /* a handle argument is NULL */
  STRAND_ERROR_INVALID_HANDLE = 9, /* not a live handle: destroyed or never made */
  STRAND_ERROR_OUT_OF_MEMORY = 10, /* an allocation failed */
  STRAND_ERROR_UNKNOWN = 11        /* any other failure */
} strand_status;

/* A static English name of the status ("ok", "invalid argument", ...);
 * "unknown status" for a value outside the enum. Never NULL. */
STRAND_API const char* strand_status_string(strand_status status);

/* The message of the last failed call on this thread ("" after a call that
 * succeeded). Owned by the library; valid until the next strand_* call on
 * the same thread (strand_last_error and strand_status_string excepted). */
STRAND_API const char* strand_last_error(void);

/* --------------------------------------------------------------- version */

/* The library's version, "MAJOR.MINOR.PATCH"; a static string. */
STRAND_API const char* strand_version(void);
/* Writes the version's numbers; any of the pointers may be NULL. */
STRAND_API strand_status strand_version_numbers(int* major, int* minor, int* patch);

/* ---------------------------------------------------------------- device */

typedef enum strand_backend_kind {
  STRAND_BACKEND_CPU = 0,
  STRAND_BACKEND_VULKAN = 1,
  STRAND_BACKEND_OPENCL = 2
} strand_backend_kind;

typedef enum strand_device_type {
  STRAND_DEVICE_DISCRETE_GPU = 0,
  STRAND_DEVICE_INTEGRATED_GPU = 1,
  STRAND_DEVICE_VIRTUAL_GPU = 2,
  STRAND_DEVICE_CPU = 3,
  STRAND_DEVICE_OTHER = 4
} strand_device_type;

/* "cpu", "vulkan", "opencl"; "unknown" otherwise. A static string. */
STRAND_API const char* strand_backend_name(strand_backend_kind kind);

#define STRAND_DEVICE_TEXT 256

/* Facts about one device as its driver reports them. Plain data: the caller
 * owns it; the strings are NUL-terminated copies (truncated to fit). */
typedef struct strand_device_info {
  strand_backend_kind backend;
  int32_t index; /* position within its backend's enumeration */
  char name[STRAND_DEVICE_TEXT];
  char driver[STRAND_DEVICE_TEXT];
  char api[STRAND_DEVICE_TEXT]; /* e.g. "Vulkan 1.3.238", "OpenCL 3.0 PoCL" */
  strand_device_type type;
  uint32_t subgroup_size; /* 0 when not reported */
  int32_t fp16;           /* 1 when supported, else 0 */
  int32_t fp64;
  int32_t float_atomics; /* 32-bit float atomic add on global memory */
  uint64_t global_memory_bytes;
  uint32_t compute_units;
} strand_device_info;

/* Number of devices of a backend; 0 (and STRAND_OK) when its driver or
 * loader is absent. */
STRAND_API strand_status strand_device_count(strand_backend_kind kind, size_t* count);

/* Describes device `index` of a backend without opening it. An index at or
 * past strand_device_count() returns STRAND_ERROR_BACKEND_UNAVAILABLE. */
STRAND_API strand_status strand_device_info_get(strand_backend_kind kind, size_t index,
                                                strand_device_info* info);

typedef struct strand_device strand_device;

/* Opens device `index` of a backend. A missing backend or an index out of
 * range returns STRAND_ERROR_BACKEND_UNAVAILABLE with the devices found in
 * the message. The caller owns *device and frees it with
 * strand_device_destroy(). */
STRAND_API strand_status strand_device_create(strand_backend_kind kind, size_t index, strand_device** device);

/* The opened device's info (see strand_device_info_get). */
STRAND_API strand_status strand_device_get_info(const strand_device* device, strand_device_info* info);

/* Frees the handle. Pipelines made on the device keep the device itself
 * open until they are destroyed too, so any destroy order is safe. */
STRAND_API strand_status strand_device_destroy(strand_device* device);

/* ----------------------------------------------------------------- stages */

/* Parameter structs: start from strand_*_params_default() and change the
 * fields you need, so that fields added in later versions keep their
 * defaults. struct_size is set by the initialiser; a struct that did not
 * come from it is rejected with STRAND_ERROR_INVALID_ARGUMENT. */

#define STRAND_MAX_SIGMAS 32

typedef enum strand_polarity {
  STRAND_POLARITY_BRIGHT = 0, /* bright ridges on a dark background */
  STRAND_POLARITY_DARK = 1    /* dark ridges on a bright background */
} strand_polarity;

/* Hessian + Frangi vesselness (strand/frangi.hpp). Input port "image"
 * (1 channel, [0,1]); outputs "vesselness" (1 ch), "direction" (2 ch) and
 * "scale" (1 ch, index of the winning sigma). */
typedef struct strand_frangi_params {
  uint32_t struct_size;
  float sigmas[STRAND_MAX_SIGMAS]; /* Gaussian scales in pixels; default {2} */
  uint32_t sigma_count;            /* 1..STRAND_MAX_SIGMAS; default 1 */
  float beta;                      /* blobness sensitivity; default 0.5 */
  float c;                         /* structureness sensitivity; default 15 */
  int32_t c_auto;                  /* 1: c = max(S)/2 per scale; default 0 */
  strand_polarity polarity;        /* default STRAND_POLARITY_BRIGHT */
} strand_frangi_params;

STRAND_API strand_frangi_params strand_frangi_params_default(void);

typedef enum strand_blur_mode {
  STRAND_BLUR_SIGN = 0,  /* Jackson 2016 Algorithm 1 */
  STRAND_BLUR_TENSOR = 1 /* orientation tensor, order independent */
} strand_blur_mode;

/* Directional blur of the direction field (strand/directional_blur.hpp).
 * Input "direction" (2 ch); output "blurred_direction" (2 ch). */
typedef struct strand_blur_params {
  uint32_t struct_size;
  float sigma;           /* Gaussian window sigma in pixels; default 1.5 */
  strand_blur_mode mode; /* default STRAND_BLUR_SIGN */
} strand_blur_params;

STRAND_API strand_blur_params strand_blur_params_default(void);

typedef enum strand_flow_border {
  STRAND_FLOW_BORDER_CLAMP = 0,
  STRAND_FLOW_BORDER_MIRROR = 1
} strand_flow_border;

/* Brox 2004 dense optical flow (strand/optical_flow.hpp; the defaults and
 * their reasons are documented there). Inputs "previous" and "image" (1 ch
 * each): make the pipeline with those two input ports. Output "flow" (2 ch,
 * u right, v down, from "previous" to "image"). */
typedef struct strand_flow_params {
  uint32_t struct_size;
  float alpha;
  float gamma;
  float epsilon;
  float eta;
  float presmooth;
  int32_t min_level_size;
  int32_t levels; /* 0: as many as min_level_size allows */
  int32_t outer_iterations;
  int32_t inner_iterations;
  int32_t sor_iterations;
  float omega;
  strand_flow_border border;
} strand_flow_params;

STRAND_API strand_flow_params strand_flow_params_default(void);

typedef struct strand_stage strand_stage;

/* Make a stage from its parameters, which are validated here (a negative
 * sigma returns STRAND_ERROR_INVALID_ARGUMENT naming "sigma"). The params
 * struct is copied; the caller keeps it. The caller owns *stage until it
 * hands it to strand_pipeline_add_stage() or frees it with
 * strand_stage_destroy(). */
STRAND_API strand_status strand_stage_create_frangi(const strand_frangi_params* params, strand_stage** stage);
STRAND_API strand_status strand_stage_create_directional_blur(const strand_blur_params* params,
                                                              strand_stage** stage);
STRAND_API strand_status strand_stage_create_optical_flow(const strand_flow_params* params,
                                                          strand_stage** stage);

/* The stage's name ("frangi", ...). Owned by the stage; valid until the
 * stage is destroyed or added to a pipeline. */
STRAND_API strand_status strand_stage_name(const strand_stage* stage, const char** name);

STRAND_API strand_status strand_stage_destroy(strand_stage* stage);

/* ----------------------------------------------------------- image views */

typedef enum strand_pixel_type {
  STRAND_PIXEL_U8 = 0,  /* scaled by 1/255 */
  STRAND_PIXEL_U16 = 1, /* scaled by 1/65535 */
  STRAND_PIXEL_F32 = 2  /* taken as is, must be finite */
} strand_pixel_type;

/* Channel order in memory; colour becomes BT.601 luma. The 4th sample of a
 * 4-channel layout (alpha, padding as in BGRx) is ignored. */
typedef enum strand_pixel_layout {
  STRAND_LAYOUT_GREY = 0,
  STRAND_LAYOUT_BGR = 1,
  STRAND_LAYOUT_RGB = 2,
  STRAND_LAYOUT_BGRA = 3,
  STRAND_LAYOUT_RGBA = 4
} strand_pixel_layout;

/* A caller's frame, not owned: the library reads it during the call it is
 * passed to and keeps no pointer to it afterwards. */
typedef struct strand_image_view {
  const void* data; /* first sample of row 0 */
  int32_t width;
  int32_t height;
  strand_pixel_type type;
  strand_pixel_layout layout;
  size_t stride_bytes; /* start of one row to the next; 0 = tightly packed */
} strand_image_view;

/* -------------------------------------------------------------- pipeline */

#define STRAND_MAX_PORTS 8

/* How a pipeline is made. Start from strand_pipeline_options_default(). The
 * port names are copied at strand_pipeline_create(); the caller keeps them. */
typedef struct strand_pipeline_options {
  uint32_t struct_size;
  int32_t width; /* frame size; every submitted frame must match */
  int32_t height;
  int32_t frames_in_flight; /* 1..8; default 2 */
  int32_t warmup_frames;    /* skipped by the latency statistics; default 3 */
  /* Input ports (1 channel each); default one port, "image". The optical
   * flow stage needs {"previous", "image"}. */
  const char* inputs[STRAND_MAX_PORTS];
  uint32_t input_count;
  /* Output ports to read back to the host for each frame; default none. */
  const char* readback[STRAND_MAX_PORTS];
  uint32_t readback_count;
} strand_pipeline_options;

STRAND_API strand_pipeline_options strand_pipeline_options_default(void);

typedef struct strand_pipeline strand_pipeline;

/* Makes an empty pipeline on a device. The pipeline keeps the device open
 * (it may be destroyed first). The caller owns *pipeline and frees it with
 * strand_pipeline_destroy(). */
STRAND_API strand_status strand_pipeline_create(strand_device* device, const strand_pipeline_options* options,
                                                strand_pipeline** pipeline);

/* Appends a stage; its inputs connect to the earlier output, or pipeline
 * input, of the same name. Takes ownership of the stage in every case, on
 * success and on failure: afterwards `stage` is no longer a valid handle
 * (calls on it return STRAND_ERROR_INVALID_HANDLE) and must not be
 * destroyed. Stages must be added before the first submit. */
STRAND_API strand_status strand_pipeline_add_stage(strand_pipeline* pipeline, strand_stage* stage);

/* Submits one frame to the pipeline's single input port and returns its id
 * in *frame_id (ids count up from 0). The frame is read (converted to float
 * grey, on the way to the device) before the call returns, so the caller may
 * reuse its memory at once. Blocks only while every frame slot is busy. A
 * frame of another size returns STRAND_ERROR_INVALID_IMAGE. */
STRAND_API strand_status strand_pipeline_submit(strand_pipeline* pipeline, const strand_image_view* frame,
                                                uint64_t* frame_id);

/* The same with one view per input port, names[i] naming the port of
 * frames[i] (e.g. "previous" and "image" for optical flow). */
STRAND_API strand_status strand_pipeline_submit_ports(strand_pipeline* pipeline, const char* const* names,
                                                      const strand_image_view* frames, size_t count,
                                                      uint64_t* frame_id);

/* *ready = 1 when frame_id is done (strand_pipeline_wait will not block). */
STRAND_API strand_status strand_pipeline_ready(strand_pipeline* pipeline, uint64_t frame_id, int* ready);

typedef struct strand_frame_result strand_frame_result;

/* Blocks until frame_id is done and hands out its results, once per frame.
 * The caller owns *result and frees it with strand_frame_result_destroy();
 * it does not depend on the pipeline (it may outlive it). An id never
 * submitted, or already collected, returns STRAND_ERROR_INVALID_ARGUMENT. */
STRAND_API strand_status strand_pipeline_wait(strand_pipeline* pipeline, uint64_t frame_id,
                                              strand_frame_result** result);

typedef struct strand_latency_stats {
  char path[STRAND_DEVICE_TEXT]; /* "image -> vesselness", "stage frangi (device)" */
  int32_t frames;
  double median_ms;
  double p90_ms;
  double max_ms;
} strand_latency_stats;

/* Latency statistics over the frames collected so far, warm-up frames
 * skipped: one entry per readback port (submit to results ready, wall
 * clock), then one per stage (device time). */
STRAND_API strand_status strand_pipeline_latency_count(const strand_pipeline* pipeline, size_t* count);
STRAND_API strand_status strand_pipeline_latency(const strand_pipeline* pipeline, size_t index,
                                                 strand_latency_stats* stats);

/* Waits for the frames still in flight and frees the pipeline and its
 * stages. Results already handed out stay valid. */
STRAND_API strand_status strand_pipeline_destroy(strand_pipeline* pipeline);

/* ---------------------------------------------------------- frame result */

/* One read-back port of a frame: 32-bit float samples, channels interleaved.
 * `data` and `name` point into the result handle (no copy) and stay valid
 * until strand_frame_result_destroy(). */
typedef struct strand_port_image {
  const char* name;
  const float* data;
  int32_t width;
  int32_t height;
  int32_t channels;
  size_t stride_bytes; /* start of one row to the next */
} strand_port_image;

STRAND_API strand_status strand_frame_result_frame_id(const strand_frame_result* result, uint64_t* frame_id);
/* Submit to results ready, wall clock, in milliseconds. */
STRAND_API strand_status strand_frame_result_latency_ms(const strand_frame_result* result, double* ms);

/* The read-back ports, in name order. */
STRAND_API strand_status strand_frame_result_port_count(const strand_frame_result* result, size_t* count);
STRAND_API strand_status strand_frame_result_port(const strand_frame_result* result, size_t index,
                                                  strand_port_image* port);
/* The port of that name; STRAND_ERROR_INVALID_ARGUMENT when it was not read
 * back. */
STRAND_API strand_status strand_frame_result_find_port(const strand_frame_result* result, const char* name,
                                                       strand_port_image* port);

/* Device time of each stage, in pipeline order; label or ms may be NULL.
 * *label is owned by the result and valid until
 * strand_frame_result_destroy(). */
STRAND_API strand_status strand_frame_result_stage_count(const strand_frame_result* result, size_t* count);
STRAND_API strand_status strand_frame_result_stage_time(const strand_frame_result* result, size_t index,
                                                        const char** label, double* ms);

STRAND_API strand_status strand_frame_result_destroy(strand_frame_result* result);

#ifdef __cplusplus
}
#endif

#endif /* STRAND_H */
