cmake_minimum_required(VERSION 3.18)
project(qhlab LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# Two extensions on purpose: hull_impl is ours (permissive, quick to rebuild);
# the exact reference links CGAL (GPLv3+, ~35 s and 1.4 GB to compile one file).
add_subdirectory(hull_impl)
option(QHLAB_BUILD_CGAL "Build the exact CGAL reference extension" ON)
if(QHLAB_BUILD_CGAL)
  add_subdirectory(oracles)
endif()
