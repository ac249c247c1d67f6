#include "shell_solver/benchmarks/benchmark_cli.hpp"

#include <cmath>
#include <cstdio>
#include <exception>

#include <nlohmann/json.hpp>

#include "shell_solver/benchmarks/linear_benchmarks.hpp"

namespace capsim::wall {
namespace {

// One JSON object on one line (nlohmann prints a non-finite number as null).
std::string result_json(const BenchmarkResult& r) {
  nlohmann::ordered_json j = {{"name", r.name},           {"n", r.n},
                              {"thickness", r.thickness}, {"value", r.value},
                              {"reference", r.reference}, {"normalized", r.normalized},
                              {"dofs", r.dofs},           {"seconds", r.seconds},
                              {"status", r.status},       {"element", r.element}};
  if (!r.path.empty()) {
    j["newton_iterations"] = r.newton_iterations;
    j["path_names"] = r.path_names;
    nlohmann::ordered_json path = nlohmann::ordered_json::array();
    for (const auto& p : r.path)
      path.push_back(
          {{"load_fraction", p.load_fraction}, {"values", p.values}, {"exact", p.exact}, {"reference", p.reference}});
    j["path"] = std::move(path);
  }
  return j.dump();
}

}  // namespace

void BenchmarkCli::add_to(CLI::App& app) {
  std::string names;
  for (const auto& s : benchmark_names()) names += (names.empty() ? "" : ", ") + s;
  command = app.add_subcommand("benchmark", "solve a standard static shell benchmark (MITC3) and print the result");
  command->add_option("name", name, "benchmark: " + names)->required();
  command->add_option("--n", n, "elements per side of the structured mesh")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_option("--thickness", thickness, "shell thickness (default: the benchmark's; the load is scaled)")
      ->check(CLI::PositiveNumber);
  command->add_option("--element", element, "shell element: mitc3 (Lee & Bathe 2004) or mitc3+ (Lee, Lee & Bathe 2014)")
      ->check(CLI::IsMember({"mitc3", "mitc3+"}))
      ->capture_default_str();
  command
      ->add_option("--steps", steps,
                   "load steps of a nonlinear benchmark (rollup, slit-annular-plate, hemisphere-nonlinear)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  command->add_flag("--json", json, "print one JSON object");
}

int BenchmarkCli::run() const {
  BenchmarkResult r;
  try {
    BenchmarkOptions o;
    o.n = n;
    o.thickness = thickness;
    o.steps = steps;
    o.element = element == "mitc3+" ? Mitc3Variant::kMitc3Plus : Mitc3Variant::kMitc3;
    r = run_benchmark(name, o);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "capsim-shell benchmark: %s\n", e.what());
    return 2;
  }
  if (json) {
    std::printf("%s\n", result_json(r).c_str());
  } else {
    std::printf(
        "%s  n = %d  thickness = %.6g  value = %.6g  reference = %.6g  normalized = %.5f  dofs = %d  "
        "seconds = %.3f  %s  %s\n",
        r.name.c_str(), r.n, r.thickness, r.value, r.reference, r.normalized, r.dofs, r.seconds, r.element.c_str(),
        r.status.c_str());
  }
  return r.status == "ok" ? 0 : 1;
}

}  // namespace capsim::wall
