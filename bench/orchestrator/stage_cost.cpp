// The cost of the W-methods' linear algebra (issue 24): for the C2SK capsule (spheroid a/b = 2,
// ζ0 = 45°, Skalak C = 1, Ca_s = 0.2) prestretched by diag(1.15, 0.92, 0.95), at each icosphere
// subdivision s, the time of the wall's tangent and mass, of the fluid's near-field operator
// (the solver's near set, near_ratio 0.5, and the narrowest, the elements holding each node),
// of their wire encoding and decoding (protocol/node_blocks.hpp), and for each stage-system form
// (orchestrator/stepping/stage_system.hpp: augmented 6N, condensed 3N) and UMFPACK ordering the
// analysis, the first and a second (numeric only) factorisation, one solve, and the factors'
// nonzeros and memory, and the local form's (G⁻¹ + γh H, Eigen's sparse LDLᵀ; its matrix also by
// UMFPACK and CHOLMOD). One CSV row per (s, near set, form, ordering) on stdout.
//   OMP_NUM_THREADS=2 build/bin/capsim_bench_stage_cost 3 4 5 6 > bench/results/stage-cost.csv
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include "fluid_solver/near_operator.hpp"
#include "geometry/icosphere.hpp"
#include "orchestrator/stepping/stage_system.hpp"
#include "protocol/node_blocks.hpp"
#include "shell_solver/membrane_tangent.hpp"

using namespace capsim;

namespace {

double seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Wire {
  Eigen::SparseMatrix<double> matrix;
  long bytes = 0;
  double seconds = 0;
};

/// Blocks through the wire's encoding and back (what the servers send and the orchestrator reads).
Wire through_wire(int block_size, const std::vector<int>& row, const std::vector<int>& col,
                  const std::vector<double>& values, int nodes) {
  Wire w;
  w.seconds = seconds([&] {
    capsim::v1::NodeBlocks msg;
    protocol::set_node_blocks(&msg, block_size, row, col, values);
    w.bytes = static_cast<long>(msg.ByteSizeLong());
    w.matrix = protocol::get_node_blocks(msg, block_size, nodes, "bench");
  });
  return w;
}

struct Form {
  const char* name;
  orch::LuOrdering ordering;
  const char* ordering_name;
};

void factor_row(const std::string& prefix, const orch::WallFluidJacobian& jac, const Form& form, double gh) {
  std::unique_ptr<orch::StageSystem> sys;
  double build = seconds([&] {
    if (std::string(form.name) == "augmented")
      sys = std::make_unique<orch::AugmentedStageSystem>(jac, form.ordering);
    else if (std::string(form.name) == "condensed")
      sys = std::make_unique<orch::CondensedStageSystem>(jac, form.ordering);
    else
      sys = std::make_unique<orch::LocalStageSystem>(jac);
  });
  std::string err;
  const double first = seconds([&] { err = sys->factor(gh).message(); });
  const double again = seconds([&] { err += sys->factor(1.3 * gh).message(); });
  const Eigen::VectorXd r = Eigen::VectorXd::Ones(3 * jac.nodes());
  Eigen::VectorXd k;
  const double solve = seconds([&] {
                         for (int i = 0; i < 5; ++i) k = sys->solve(r);
                       }) /
                       5;
  long nnz = 0, factor_nnz = 0;
  double factor_bytes = 0;
  if (auto* a = dynamic_cast<orch::AugmentedStageSystem*>(sys.get()))
    nnz = a->augmented_nonzeros(), factor_nnz = a->lu().lu_nonzeros(), factor_bytes = a->lu().factor_bytes();
  if (auto* c = dynamic_cast<orch::CondensedStageSystem*>(sys.get()))
    nnz = c->nonzeros(), factor_nnz = c->lu().lu_nonzeros(), factor_bytes = c->lu().factor_bytes();
  if (auto* l = dynamic_cast<orch::LocalStageSystem*>(sys.get()))  // L: a double and an index per nonzero
    nnz = l->nonzeros(), factor_nnz = l->factor_nonzeros(), factor_bytes = 12.0 * factor_nnz;
  std::printf("%s,%s,%s,%ld,%.4f,%.4f,%.4f,%.5f,%ld,%.2f,%s\n", prefix.c_str(), form.name, form.ordering_name, nnz,
              build, first, again, solve, factor_nnz, factor_bytes / 1e6, err.empty() ? "ok" : err.c_str());
  std::fflush(stdout);
}

/// The local form's matrix K = G⁻¹ + γh H (stage_system.hpp) by other sparse solvers than its
/// own (Eigen's SimplicialLDLT): UMFPACK's LU and CHOLMOD's LDLᵀ, for the comparison.
void local_rows(const std::string& prefix, const orch::WallFluidJacobian& jac, double gh) {
  const int n3 = 3 * jac.nodes();
  Eigen::VectorXd ginv(n3);
  for (int i = 0; i < jac.nodes(); ++i) {
    const double d = jac.M.col(i).sum(), a = -(jac.A.coeff(3 * i, 3 * i) + jac.A.coeff(3 * i + 1, 3 * i + 1) +
                                               jac.A.coeff(3 * i + 2, 3 * i + 2)) /
                                             3;
    ginv.segment<3>(3 * i).setConstant(d / a);
  }
  Eigen::SparseMatrix<double> D(n3, n3);
  D.setIdentity();
  D.diagonal() = ginv;
  const Eigen::SparseMatrix<double> K = D + gh * jac.H;
  const Eigen::VectorXd r = Eigen::VectorXd::Ones(n3);
  {
    orch::SparseLu lu;
    std::string err;
    const double first = seconds([&] {
      err = lu.analyse(K).message();
      err += lu.factor(K).message();
    });
    const double again = seconds([&] { err += lu.factor(K).message(); });
    const double solve = seconds([&] { lu.solve(r); });
    std::printf("%s,local,umfpack-amd,%ld,0,%.4f,%.4f,%.5f,%ld,%.2f,%s\n", prefix.c_str(), K.nonZeros(), first, again,
                solve, lu.lu_nonzeros(), lu.factor_bytes() / 1e6, err.empty() ? "ok" : err.c_str());
  }
  {
    Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
    llt.setMode(Eigen::CholmodLDLt);
    const double first = seconds([&] { llt.compute(K); });
    const double again = seconds([&] { llt.factorize(K); });
    const double solve = seconds([&] { llt.solve(r); });
    std::printf("%s,local,cholmod-ldlt,%ld,0,%.4f,%.4f,%.5f,%ld,%.2f,%s\n", prefix.c_str(), K.nonZeros(), first, again,
                solve, 0L, 0.0, llt.info() == Eigen::Success ? "ok" : "not positive definite");
  }
  {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
    const double first = seconds([&] { llt.compute(K); });
    const double again = seconds([&] { llt.factorize(K); });
    const double solve = seconds([&] { llt.solve(r); });
    std::printf("%s,local,cholmod-supernodal-llt,%ld,0,%.4f,%.4f,%.5f,%ld,%.2f,%s\n", prefix.c_str(), K.nonZeros(),
                first, again, solve, 0L, 0.0, llt.info() == Eigen::Success ? "ok" : "not positive definite");
  }
  std::fflush(stdout);
}

void run(int s) {
  geo::Mesh ref = geo::make_sphere(geo::BaseSolid::kIcosahedron, s);
  geo::map_to_spheroid(ref.X, 2.0, 45.0);
  geo::Points X = ref.X;
  X.col(0) *= 1.15, X.col(1) *= 0.92, X.col(2) *= 0.95;
  const int n = ref.num_nodes();
  wall::MembraneOptions mo;
  mo.law = wall::Law::kSkalak;
  mo.shear_modulus = 1.0 / 0.2;
  const wall::MembraneTangent tangent(ref, mo);
  wall::NodeBlocks H, M;  // the tangent's stable part, as the W-methods ask for it (remote_side.cpp)
  const double t_h = seconds([&] { H = tangent.tangent(X, true); }), t_m = seconds([&] { M = tangent.mass(X); });
  const Wire Hw = through_wire(9, H.row, H.col, H.values, n), Mw = through_wire(1, M.row, M.col, M.values, n);
  const fluid::NearFieldOperator near(ref, fluid::BimOptions{});
  const double kGamma = orch::kRos2Gamma, kStep = 0.1;  // ROS2's γ h at a step of 0.1 (C2SK at s = 4)
  // A pair, not a structured binding: clang 14 (CI's sanitizer build) refuses a lambda capturing one.
  for (const std::pair<const char*, double>& near_set :
       {std::pair<const char*, double>{"solver-0.5", 0.0}, {"own-elements", 1e-3}}) {
    const char* set = near_set.first;
    const double ratio = near_set.second;
    fluid::OperatorBlocks A;
    const double t_a = seconds([&] { A = near.blocks(X, ratio); });
    const Wire Aw = through_wire(9, A.row, A.col, A.values, n);
    const orch::WallFluidJacobian jac{Aw.matrix, Hw.matrix, Mw.matrix};
    char prefix[512];
    std::snprintf(prefix, sizeof prefix, "%d,%d,%s,%zu,%zu,%.4f,%.4f,%.4f,%ld,%.4f", s, n, set, A.size(), H.size(), t_h,
                  t_m, t_a, Hw.bytes + Mw.bytes + Aw.bytes, Hw.seconds + Mw.seconds + Aw.seconds);
    local_rows(prefix, jac, kGamma * kStep);
    for (const Form& f :
         {Form{"local", orch::LuOrdering::kAmd, "eigen-ldlt"}, Form{"condensed", orch::LuOrdering::kAmd, "amd"},
          Form{"condensed", orch::LuOrdering::kMetis, "metis"}, Form{"augmented", orch::LuOrdering::kAmd, "amd"},
          Form{"augmented", orch::LuOrdering::kMetis, "metis"}}) {
      // Their factorisations take seconds at s = 4 and grow as N^1.5: not run beyond.
      const std::string name = f.name;
      if ((name == "augmented" && s > 4) || (name == "condensed" && s > 5)) continue;
      factor_row(prefix, jac, f, kGamma * kStep);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::printf(
      "subdivisions,nodes,near_set,near_blocks,tangent_blocks,tangent_s,mass_s,near_operator_s,wire_bytes,"
      "wire_encode_decode_s,form,ordering,matrix_nonzeros,condense_s,analyse_and_factor_s,refactor_s,solve_s,"
      "lu_nonzeros,lu_mbytes,status\n");
  for (int i = 1; i < argc; ++i) run(std::atoi(argv[i]));
  return 0;
}
