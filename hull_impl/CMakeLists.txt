# Our Quickhull: header-per-concept C++17, one pybind11 module qhlab.hull_impl._core.
pybind11_add_module(_core MODULE bindings/module.cpp)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(NOT MSVC)
  # -O3 for the hot loops (plane tests over conflict lists); no -ffast-math: the exact predicates
  # and the fat-plane tests rely on IEEE rounding.
  target_compile_options(_core PRIVATE -O3 -Wall -Wextra -Wno-unused-parameter)
endif()
install(TARGETS _core LIBRARY DESTINATION qhlab/hull_impl)
