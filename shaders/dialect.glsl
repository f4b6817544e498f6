// The common subset of GLSL 4.50 and OpenCL C 1.2 that the shared
// per-pixel files are written in. File convention:
//   shaders/<p>_math.glsl  per-pixel functions of program <p>, included by
//                          both shaders/<p>.comp (which enables
//                          GL_GOOGLE_include_directive) and kernels/<p>.cl
//   shaders/dialect.glsl   this file: the macros for the dialect differences
//   kernels/common.clh     the preamble of every kernels/*.cl (OpenCL only)
// In the subset, lowercase names are OpenCL C's (float2, fabs, fmax; GLSL
// maps them), UPPERCASE macros spell what differs in each (INLINE, FLOAT2(),
// TO_FLOAT(), STRUCT()). Float literals carry the f suffix (an unsuffixed
// literal is a double in OpenCL C). Functions take and return values only:
// buffers, qualifiers, barriers and atomics stay in the program files.
#ifndef STRAND_DIALECT_GLSL
#define STRAND_DIALECT_GLSL

// clang for a host target (syntax checks by hand) defines only the second.
#if defined(__OPENCL_VERSION__) || defined(__OPENCL_C_VERSION__)
#define INLINE inline
#define FLOAT2(x, y) ((float2)(x, y))
#define FLOAT3(x, y, z) ((float3)(x, y, z))
#define FLOAT4(x, y, z, w) ((float4)(x, y, z, w))
#define TO_FLOAT(x) ((float)(x))
#define TO_INT(x) ((int)(x))
#define BITS_TO_FLOAT(u) as_float(u)
// FP_CONTRACT OFF (kernels/common.clh) already forbids fusing.
#define PRECISE
// C needs the typedef to use the bare name.
#define STRUCT(name) \
  typedef struct name name; \
  struct name
#else
#define INLINE
#define float2 vec2
#define float3 vec3
#define float4 vec4
#define FLOAT2(x, y) vec2(x, y)
#define FLOAT3(x, y, z) vec3(x, y, z)
#define FLOAT4(x, y, z, w) vec4(x, y, z, w)
#define TO_FLOAT(x) float(x)
#define TO_INT(x) int(x)
#define BITS_TO_FLOAT(u) uintBitsToFloat(u)
// No fused multiply-add in this value's expression (SPIR-V NoContraction).
#define PRECISE precise
#define STRUCT(name) struct name
#define fabs abs
#define fmax max
#endif

#endif  // STRAND_DIALECT_GLSL
