# Compile settings for the project's own targets. Nothing here is exported:
# consumers of the installed package get only cxx_std_17 and the include path.

if(CPATCH_SANITIZE)
  # Applied globally on purpose: every target, including tests, must be built
  # with the same sanitizer runtime. float-cast-overflow (a NaN or an
  # out-of-range value converted to an integer, e.g. a pixel index from a bad
  # point) is UB that neither compiler's "undefined" group includes.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  # Under ASan Eigen switches to its own aligned allocator (the offset to
  # the malloc'd block stored just before the buffer); Debian's PCL, built
  # without ASan, uses malloc and free directly. An Eigen buffer allocated
  # on one side and freed on the other (a PCL feature estimator's, in
  # template matching) is then a heap overflow, found or not depending on
  # what the compiler inlines. One allocator on both sides; Eigen's
  # assertions (on in this Debug build) check that malloc aligns to 16.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# cpatch_configure_target(<target> [USES_PCL])
#   Warnings for our code; -march=native only when requested and only for
#   translation units that never see PCL objects: Debian's PCL is built for
#   baseline x86-64, and mixing it with AVX code breaks Eigen's alignment
#   assumptions across the library boundary.
function(cpatch_configure_target target)
  cmake_parse_arguments(ARG "USES_PCL" "" "" ${ARGN})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(CPATCH_NATIVE AND NOT ARG_USES_PCL AND NOT CPATCH_SANITIZE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
