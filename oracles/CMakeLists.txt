# The exact reference (CGAL Convex_hull_3 with exact predicates): its own extension
# qhlab.oracles._cgal, so hull_impl stays permissive and quick to rebuild.
find_package(CGAL REQUIRED)
pybind11_add_module(_cgal MODULE cgal/reference.cpp)
target_link_libraries(_cgal PRIVATE CGAL::CGAL)
install(TARGETS _cgal LIBRARY DESTINATION qhlab/oracles)
