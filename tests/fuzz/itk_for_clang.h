// Included first in extract/'s sources in the fuzz build (FABRICA_FUZZ): Debian's ITK 5.2 was
// configured with GCC, and its itk_compiler_detection.h stops any other compiler with "#error
// Unsupported compiler". clang takes libstdc++ and GCC's ABI, so ITK's GCC feature table holds
// for it too: the header is read once as if by GCC 12.2, and clang's macros are put back.
#pragma once
#if defined(__clang__) && !defined(ITK_COMPILER_DETECTION_H)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbuiltin-macro-redefined"
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include <itk_compiler_detection.h>
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#define __clang__ 1
#pragma clang diagnostic pop
#endif
