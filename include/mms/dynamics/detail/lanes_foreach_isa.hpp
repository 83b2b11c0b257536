// mms/dynamics/detail/lanes_foreach_isa.hpp — compiles one lane source (the file named by the
// macro MMS_LANES_PASS) once per instruction set, each pass in its own namespace
// mms::dynamics::lanes::<isa> and with the compiler told to generate code for that ISA, so that a
// program built without -m flags holds an SSE2, an AVX2 and an AVX-512 copy of the batch kernels
// and lanes::active_isa() picks one at run time (batch_math.hpp). No include guard: each header
// with lane code includes it once, after setting MMS_LANES_PASS.
//
// In a pass: MMS_LANES_ISA is the namespace name (sse2, avx2, avx512) and MMS_LANES_WIDTH the
// lanes per vector (2, 4, 8). Every function the pass file defines, function templates, class
// members and lambdas included, is compiled for the pass's ISA (#pragma GCC target on g++,
// #pragma clang attribute on clang: on both, a template defined inside the region keeps the target
// in its instantiations, while templates defined outside it (Eigen, std) instantiated from inside
// stay at the build's baseline and are merely inlined: checked on g++ 12 and clang 14 by their
// code, tests/dynamics/lanes_dispatch.test.cpp runs every pass). The ISA macros (__AVX2__, ...)
// are NOT redefined by clang inside a region: pass code selects by MMS_LANES_WIDTH only. Values
// cross from one pass to the baseline code by pointer or reference only (a vector's calling
// convention differs by ISA).
#ifndef MMS_LANES_PASS
#error "define MMS_LANES_PASS (the lane source to compile per ISA) before including lanes_foreach_isa.hpp"
#endif

// SSE2: x86-64's baseline (and the generic pass elsewhere): the build's own flags, no region.
#define MMS_LANES_ISA sse2
#define MMS_LANES_WIDTH 2
#include "mms/dynamics/detail/lanes_pass.hpp"

#if MMS_LANES_DISPATCH
// AVX2 + FMA (x86-64-v3's vector set).
#define MMS_LANES_ISA avx2
#define MMS_LANES_WIDTH 4
#define MMS_LANES_TARGET "avx2,fma,bmi,bmi2,lzcnt,popcnt,f16c"
#include "mms/dynamics/detail/lanes_pass.hpp"

// AVX-512 F/DQ/BW/VL/CD + AVX2 + FMA (x86-64-v4's vector set).
#define MMS_LANES_ISA avx512
#define MMS_LANES_WIDTH 8
#define MMS_LANES_TARGET "avx512f,avx512dq,avx512bw,avx512vl,avx512cd,avx2,fma,bmi,bmi2,lzcnt,popcnt,f16c"
#include "mms/dynamics/detail/lanes_pass.hpp"
#endif

#undef MMS_LANES_PASS
