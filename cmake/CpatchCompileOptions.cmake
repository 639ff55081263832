# Compile settings for the project's own targets. Nothing here is exported:
# consumers of the installed package get only cxx_std_17 and the include path.

if(CPATCH_SANITIZE)
  # Applied globally on purpose: every target, including tests, must be built
  # with the same sanitizer runtime.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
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
