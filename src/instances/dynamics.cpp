// src/instances/dynamics.cpp — the explicit instantiation definitions of extern_templates.hpp's
// "dynamics" entries (the mms_instances library, cmake/mms_helpers.cmake); the other units' entries
// stay declarations here, so each specialization is compiled in exactly one of these files.
#define MMS_INSTANCE_dynamics template
#include "extern_templates.hpp"
