// catra._planner: the planner's grid posterior (QUEST+, Watson 2017; the
// psi-marginal method, Prins 2013) for Python, through pybind11. The
// questplus-style QuestPlus class (python/catra/questplus.py) is written on
// top of GridPosterior here; this file only converts between Python's
// dicts, lists and NumPy arrays and planner/grid_posterior.h.
//
// Dimension order: Python dicts keep insertion order, so a dict's keys are
// the declared order of planner::GridSpec (row-major, last fastest), and the
// arrays returned (posterior, expected_entropies) have one axis per
// dimension in that order.
//
// Errors: every catra::Error becomes ValueError with its message; indices out
// of range (which the C++ treats as a bug and aborts on) are checked here and
// raise IndexError, so no Python input can stop the interpreter.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/version.h"
#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

namespace py = pybind11;
using catra::planner::GridDimension;
using catra::planner::GridPosterior;
using catra::planner::GridSpec;

namespace {

// A dict {name: value or sequence of values} as grid dimensions, in key order.
std::vector<GridDimension> dimensions(const py::dict& d, const char* what) {
  std::vector<GridDimension> out;
  for (auto item : d) {
    GridDimension dim;
    dim.name = py::cast<std::string>(py::str(item.first));
    py::handle v = item.second;
    if (py::isinstance<py::str>(v)) throw py::value_error(std::string(what) + " " + dim.name + ": values must be numbers");
    if (py::isinstance<py::sequence>(v) || py::hasattr(v, "__array__")) {
      py::array_t<double, py::array::c_style | py::array::forcecast> a(py::reinterpret_borrow<py::object>(v));
      if (a.ndim() > 1) throw py::value_error(std::string(what) + " " + dim.name + ": values must be one-dimensional");
      dim.values.assign(a.data(), a.data() + a.size());
    } else {
      dim.values.push_back(py::cast<double>(v));
    }
    out.push_back(std::move(dim));
  }
  return out;
}

std::vector<double> values_of(py::handle v) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a(py::reinterpret_borrow<py::object>(v));
  return {a.data(), a.data() + a.size()};
}

// A grid array: one axis per dimension, declared order.
py::array_t<double> grid_array(const std::vector<double>& data, const std::vector<GridDimension>& dims) {
  std::vector<py::ssize_t> shape;
  for (const GridDimension& d : dims) shape.push_back(static_cast<py::ssize_t>(d.values.size()));
  py::array_t<double> a(shape);
  std::copy(data.begin(), data.end(), a.mutable_data());
  return a;
}

py::array_t<double> vector_array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict named(const std::vector<GridDimension>& dims, const std::vector<double>& values) {
  py::dict d;
  for (std::size_t i = 0; i < dims.size(); ++i) d[py::str(dims[i].name)] = values[i];
  return d;
}

std::size_t parameter(const GridPosterior& p, const std::string& name) {
  const std::optional<std::size_t> i = p.parameter_index(name);
  if (!i) throw py::key_error("unknown parameter \"" + name + "\"");
  return *i;
}

template <class T>
T unwrap(catra::Result<T> r) {
  if (!r.ok()) throw py::value_error(r.error().message);
  return std::move(r).value();
}

void check(const catra::Status& s) {
  if (!s.ok()) throw py::value_error(s.error().message);
}

// The stimulus of an update: a dict by name (any order) or a sequence in
// declared order.
std::vector<double> stimulus_values(const GridPosterior& p, py::handle stimulus) {
  const auto& dims = p.spec().stimuli;
  if (py::isinstance<py::dict>(stimulus)) {
    py::dict d = py::reinterpret_borrow<py::dict>(stimulus);
    std::vector<double> x;
    for (const GridDimension& dim : dims) {
      if (!d.contains(py::str(dim.name))) throw py::key_error("stimulus: missing \"" + dim.name + "\"");
      x.push_back(py::cast<double>(d[py::str(dim.name)]));
    }
    if (d.size() != dims.size()) throw py::key_error("stimulus: names other than the grid's stimulus dimensions");
    return x;
  }
  std::vector<double> x = values_of(stimulus);
  if (x.size() != dims.size())
    throw py::value_error("stimulus: " + std::to_string(x.size()) + " values for " + std::to_string(dims.size()) +
                          " stimulus dimensions");
  return x;
}

}  // namespace

PYBIND11_MODULE(_planner, m) {
  m.doc() = "catra's QUEST+ grid posterior (planner/grid_posterior.h) for Python";
  m.attr("__version__") = catra::kSoftwareVersion;

  m.def("psychometric_names", &catra::planner::psychometric_names,
        "The built-in psychometric functions, by registry name (planner/psychometric.h).");

  py::class_<catra::planner::StimulusChoice>(m, "StimulusChoice", "The next stimulus of least expected entropy.")
      .def_readonly("index", &catra::planner::StimulusChoice::index, "row-major index in the stimulus grid")
      .def_readonly("values", &catra::planner::StimulusChoice::stimulus, "one value per stimulus dimension")
      .def_readonly("expected_entropy", &catra::planner::StimulusChoice::expected_entropy, "nats")
      .def("__repr__", [](const catra::planner::StimulusChoice& c) {
        return "StimulusChoice(index=" + std::to_string(c.index) +
               ", expected_entropy=" + std::to_string(c.expected_entropy) + ")";
      });

  py::class_<GridPosterior>(m, "GridPosterior",
                            "A posterior over a grid of psychometric-function parameters with the QUEST+\n"
                            "choice of the next stimulus (Watson 2017), or psi-marginal with `marginalise`.")
      .def(py::init([](const std::string& function, const py::dict& parameters, const py::dict& stimuli,
                       const std::vector<std::string>& outcomes, const std::optional<py::dict>& prior,
                       const std::vector<std::string>& marginalise, double tie_tolerance) {
             std::shared_ptr<const catra::planner::PsychometricFunction> f =
                 unwrap(catra::planner::make_psychometric(function));
             GridSpec spec;
             spec.parameters = dimensions(parameters, "parameter");
             spec.stimuli = dimensions(stimuli, "stimulus");
             spec.outcomes = outcomes;
             spec.marginalise = marginalise;
             spec.tie_tolerance = tie_tolerance;
             if (prior && !prior->empty()) {
               // By name; a parameter left out is uniform (as in questplus).
               for (auto item : *prior) {
                 const std::string name = py::cast<std::string>(py::str(item.first));
                 bool known = false;
                 for (const GridDimension& d : spec.parameters) known = known || d.name == name;
                 if (!known) throw py::value_error("prior: \"" + name + "\" is not a parameter of the grid");
               }
               for (const GridDimension& d : spec.parameters) {
                 if (prior->contains(py::str(d.name)))
                   spec.prior.push_back(values_of((*prior)[py::str(d.name)]));
                 else
                   spec.prior.emplace_back(d.values.size(), 1.0);
               }
             }
             return unwrap(GridPosterior::create(f, std::move(spec)));
           }),
           py::arg("function"), py::arg("parameters"), py::arg("stimuli"), py::arg("outcomes"),
           py::arg("prior") = py::none(), py::arg("marginalise") = std::vector<std::string>{},
           py::arg("tie_tolerance") = 1e-9,
           "function: a registry name (psychometric_names()); parameters, stimuli: {name: value or values},\n"
           "in the order the posterior's axes take; outcomes: names, the first being the function's p(first);\n"
           "prior: {name: weights} (others uniform); marginalise: parameters left out of the entropy;\n"
           "tie_tolerance: relative distance from the least expected entropy that counts as a tie (0: exact).")
      .def_property_readonly("parameter_names",
                             [](const GridPosterior& p) {
                               std::vector<std::string> n;
                               for (const auto& d : p.spec().parameters) n.push_back(d.name);
                               return n;
                             })
      .def_property_readonly("stimulus_names",
                             [](const GridPosterior& p) {
                               std::vector<std::string> n;
                               for (const auto& d : p.spec().stimuli) n.push_back(d.name);
                               return n;
                             })
      .def_property_readonly("outcomes", [](const GridPosterior& p) { return p.spec().outcomes; })
      .def_property_readonly("parameter_points", &GridPosterior::parameter_points)
      .def_property_readonly("stimulus_points", &GridPosterior::stimulus_points)
      .def_property_readonly("responses", &GridPosterior::responses)
      .def_property_readonly("outcome_counts", &GridPosterior::outcome_counts)
      .def("update",
           [](GridPosterior& p, py::handle stimulus, py::handle outcome) {
             const std::vector<double> x = stimulus_values(p, stimulus);
             if (py::isinstance<py::str>(outcome)) {
               check(p.update(x, py::cast<std::string>(outcome)));
             } else {
               check(p.update(x, py::cast<int>(outcome)));
             }
           },
           py::arg("stimulus"), py::arg("outcome"),
           "Tells the answer (an outcome name or index) to the stimulus shown ({name: value} or values in order).")
      .def("update_index",
           [](GridPosterior& p, std::size_t stimulus_index, int outcome) {
             if (stimulus_index >= p.stimulus_points()) throw py::index_error("stimulus index out of range");
             if (outcome < 0 || outcome >= p.outcome_count()) throw py::index_error("outcome index out of range");
             p.update_index(stimulus_index, outcome);
           },
           py::arg("stimulus_index"), py::arg("outcome"))
      .def("next", &GridPosterior::next, "The candidate of least expected entropy (first in row-major order on a tie).")
      .def("expected_entropies",
           [](const GridPosterior& p) { return grid_array(p.expected_entropies(), p.spec().stimuli); },
           "Expected posterior entropy (nats) after one more answer, for every candidate: one axis per stimulus dimension.")
      .def("stimulus_at",
           [](const GridPosterior& p, std::size_t i) {
             if (i >= p.stimulus_points()) throw py::index_error("stimulus index out of range");
             return named(p.spec().stimuli, p.stimulus_at(i));
           },
           py::arg("stimulus_index"))
      .def("mode", [](const GridPosterior& p) { return named(p.spec().parameters, p.mode()); },
           "The joint mode, the first maximum in row-major order.")
      .def("mean", [](const GridPosterior& p, const std::string& n) { return p.mean(parameter(p, n)); },
           py::arg("parameter"))
      .def("sd", [](const GridPosterior& p, const std::string& n) { return p.sd(parameter(p, n)); },
           py::arg("parameter"))
      .def("quantile",
           [](const GridPosterior& p, const std::string& n, double q) {
             if (!(q >= 0.0 && q <= 1.0)) throw py::value_error("quantile: q must be in [0, 1]");
             return p.quantile(parameter(p, n), q);
           },
           py::arg("parameter"), py::arg("q"))
      .def("credible_interval",
           [](const GridPosterior& p, const std::string& n, double mass) {
             if (!(mass > 0.0 && mass <= 1.0)) throw py::value_error("credible_interval: mass must be in (0, 1]");
             return p.credible_interval(parameter(p, n), mass);
           },
           py::arg("parameter"), py::arg("mass"))
      .def("marginal", [](const GridPosterior& p, const std::string& n) { return vector_array(p.marginal(parameter(p, n))); },
           py::arg("parameter"))
      .def("entropy", &GridPosterior::entropy, "Of the joint posterior, nats.")
      .def("criterion_entropy", &GridPosterior::criterion_entropy,
           "Of the marginal over the parameters not marginalised, nats.")
      .def_property_readonly("posterior",
                             [](const GridPosterior& p) { return grid_array(p.posterior(), p.spec().parameters); },
                             "Normalised; one axis per parameter dimension, declared order.")
      .def("__copy__", [](const GridPosterior& p) { return GridPosterior(p); })
      .def("__deepcopy__", [](const GridPosterior& p, py::dict) { return GridPosterior(p); }, py::arg("memo"));
}
