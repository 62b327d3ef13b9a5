# Our Quickhull: header-per-concept C++17, one pybind11 module qhlab.hull_impl._core.
pybind11_add_module(_core MODULE bindings/module.cpp)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
install(TARGETS _core LIBRARY DESTINATION qhlab/hull_impl)
