// mms/dynamics/detail/lanes_pass.hpp — one pass of lanes_foreach_isa.hpp: MMS_LANES_PASS inside
// namespace mms::dynamics::lanes::MMS_LANES_ISA, compiled for MMS_LANES_TARGET (a target string)
// when it is defined. No include guard; undefines the pass's macros at the end.
#if defined(MMS_LANES_TARGET)
#define MMS_LANES_PRAGMA_(x) _Pragma(#x)
#define MMS_LANES_PRAGMA(x) MMS_LANES_PRAGMA_(x)
#if defined(__clang__)
MMS_LANES_PRAGMA(clang attribute push(__attribute__((target(MMS_LANES_TARGET))), apply_to = function))
#else
#pragma GCC push_options
MMS_LANES_PRAGMA(GCC target(MMS_LANES_TARGET))
#endif
#endif

namespace mms::dynamics::lanes::MMS_LANES_ISA {
#include MMS_LANES_PASS
} // namespace mms::dynamics::lanes::MMS_LANES_ISA

#if defined(MMS_LANES_TARGET)
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#undef MMS_LANES_PRAGMA
#undef MMS_LANES_PRAGMA_
#undef MMS_LANES_TARGET
#endif
#undef MMS_LANES_ISA
#undef MMS_LANES_WIDTH
