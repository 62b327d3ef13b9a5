#include <pybind11/pybind11.h>
namespace py = pybind11;
PYBIND11_MODULE(_cgal, m) { m.doc() = "quickhull-lab exact reference (being built)"; }
