// pybind11 binding: qhlab.hull_impl._core.build(points, strategy, precision, tolerance, trace,
// merge_larger, keep_plane, mutant, safety_nets, finite_checked) -> dict. Input validation (shape, dtype, finiteness) happens in the
// Python wrapper; this layer re-checks shape and finiteness cheaply so it can never read out of
// bounds. The GIL is released while the hull is built.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "qh/quickhull.h"

namespace py = pybind11;

namespace {

template <class V>
py::array_t<typename V::value_type> to_array(const V& v) {
  py::array_t<typename V::value_type> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

qh::Strategy parse_strategy(const std::string& s) {
  if (s == "talk") return qh::Strategy::Talk;
  if (s == "qhull") return qh::Strategy::Qhull;
  if (s == "extent") return qh::Strategy::Extent;
  if (s == "scaled") return qh::Strategy::Scaled;
  if (s == "absolute") return qh::Strategy::Absolute;
  if (s == "margin") return qh::Strategy::Margin;
  if (s == "exact") return qh::Strategy::Exact;
  throw py::value_error("unknown epsilon strategy '" + s + "'");
}

py::dict build(py::array_t<double, py::array::c_style | py::array::forcecast> pts, const std::string& strategy,
               const std::string& precision, double tolerance, bool trace, bool merge_larger, bool keep_plane,
               int mutant, bool safety_nets, bool finite_checked) {
  if (pts.ndim() != 2 || pts.shape(1) != 3) throw py::value_error("points must have shape (N, 3)");
  const py::ssize_t n = pts.shape(0);
  if (n < 1) throw py::value_error("points is empty");
  if (n > 150000000) throw py::value_error("too many points (max 150 million)");
  if (precision != "float32" && precision != "float64") throw py::value_error("precision must be 'float32' or 'float64'");
  qh::Options opt;
  opt.strategy = parse_strategy(strategy);
  opt.tolerance = tolerance;
  opt.trace = trace;
  opt.merge_larger = merge_larger;
  opt.keep_plane = keep_plane;
  if (mutant < 0 || mutant > qh::kSkipValidate) throw py::value_error("unknown mutant id");
  opt.mutant = mutant;
  opt.safety_nets = safety_nets;
  const double* data = pts.data();
  // The Python wrapper has already rejected NaN/inf (with the offending row in its message), so
  // it passes finite_checked=true and the 3N-value scan is not done twice; a direct call keeps it.
  if (!finite_checked)
    for (py::ssize_t i = 0; i < 3 * n; ++i)
      if (!std::isfinite(data[i])) throw py::value_error("points contain NaN or inf");
  qh::Result R;
  {
    py::gil_scoped_release release;
    if (precision == "float32") {
      qh::Quickhull<float> q;
      R = q.build(data, int32_t(n), opt);
    } else {
      qh::Quickhull<double> q;
      R = q.build(data, int32_t(n), opt);
    }
  }
  py::dict out;
  const char* names[3] = {"ok", "degenerate", "failed"};
  out["status"] = names[int(R.status)];
  out["dimension"] = R.dimension;
  out["message"] = R.message;
  out["epsilon"] = R.epsilon;
  out["face_sizes"] = to_array(R.face_sizes);
  out["face_indices"] = to_array(R.face_indices);
  py::array_t<double> planes({static_cast<py::ssize_t>(R.planes.size() / 4), py::ssize_t(4)});
  if (!R.planes.empty()) std::copy(R.planes.begin(), R.planes.end(), planes.mutable_data());
  out["planes"] = planes;
  out["vertex_ids"] = to_array(R.vertex_ids);
  out["outline"] = to_array(R.outline);
  py::dict mesh;
  mesh["edge_tail"] = to_array(R.edge_tail);
  mesh["edge_twin"] = to_array(R.edge_twin);
  mesh["edge_next"] = to_array(R.edge_next);
  mesh["edge_prev"] = to_array(R.edge_prev);
  mesh["edge_face"] = to_array(R.edge_face);
  mesh["face_edge"] = to_array(R.face_edge);
  out["mesh"] = mesh;
  py::dict st;
  st["iterations"] = R.count.iterations;
  st["merges"] = R.count.merges;
  st["repairs"] = R.count.repairs_triangle + R.count.repairs_edge;
  st["repairs_triangle"] = R.count.repairs_triangle;
  st["repairs_edge"] = R.count.repairs_edge;
  st["horizon_edges"] = R.count.horizon_edges;
  st["max_horizon"] = R.count.max_horizon;
  st["orphans"] = R.count.orphans;
  st["plane_tests"] = R.count.plane_tests;
  st["exact_tests"] = R.count.exact_tests;
  st["prefiltered"] = R.count.prefiltered;
  st["merges_refused"] = R.count.merges_refused;
  st["coplanar_merges"] = R.count.coplanar_merges;
  st["folds_removed"] = R.count.folds_removed;
  st["coplanar_splits"] = R.count.coplanar_splits;
  st["coplanar_groups"] = R.count.coplanar_groups;
  st["horizons_widened"] = R.count.horizons_widened;
  st["eyes_deferred"] = R.count.eyes_deferred;
  st["eyes_inverted"] = R.count.eyes_inverted;
  st["pockets_merged"] = R.count.pockets_merged;
  st["exact_planes"] = R.count.exact_planes;
  st["reflex_cuts"] = R.count.reflex_cuts;
  st["contain_tested"] = R.count.contain_tested;
  st["contain_walked"] = R.count.contain_walked;
  st["contain_reinserted"] = R.count.contain_reinserted;
  st["contain_partial"] = R.count.contain_partial;
  st["pool_bytes"] = R.pool_bytes;
  st["scale_exponent"] = R.scale_exponent;
  st["seconds"] = R.seconds;
  st["max_vertex_offset_eps"] = R.max_vertex_offset_eps;
  st["max_concavity_eps"] = R.max_concavity_eps;
  st["max_coplanar_eps"] = R.max_coplanar_eps;
  out["stats"] = st;
  if (trace) {
    py::list tl;
    for (const auto& t : R.trace) {
      py::dict d;
      d["iteration"] = t.iteration;
      d["eye"] = t.eye;
      d["horizon"] = t.horizon;
      d["new_faces"] = t.new_faces;
      d["merges"] = t.merges;
      d["repairs"] = t.repairs;
      d["valid"] = t.valid;
      d["message"] = t.message;
      tl.append(d);
    }
    out["trace"] = tl;
  } else {
    out["trace"] = py::none();
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "quickhull-lab hull core: the talk's 3D Quickhull in C++17";
  m.def("build", &build, py::arg("points"), py::arg("strategy") = "talk", py::arg("precision") = "float32",
        py::arg("tolerance") = 1e-4, py::arg("trace") = false, py::arg("merge_larger") = true,
        py::arg("keep_plane") = false, py::arg("mutant") = 0, py::arg("safety_nets") = true,
        py::arg("finite_checked") = false);
}
