// The small Maros-Meszaros problems (../shared/data/maros_meszaros, format in its README):
// every problem is solved to 1e-9 scaled residuals (primal, dual, duality gap, complementarity)
// or is listed below with the reason it is not; objectives are cross-checked against Clp's QP
// solver (coinor-libclp-dev) and against the CVXOPT values quoted in the data set's README.

#include <catch2/catch.hpp>

#include <ClpCholeskyBase.hpp>
#include <ClpInterior.hpp>
#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "qp/dense_qp.h"
#include "qp/qp_residuals.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using stork::qp::DenseQp;
using stork::qp::DenseQpResult;
using stork::qp::DenseQpSettings;
using stork::qp::KktResiduals;
using stork::qp::Status;

struct MmProblem {
  std::string name;
  int n = 0, mc = 0;
  double r = 0.0;
  MatrixXd P, C;
  VectorXd q, l, u, lb, ub;
};

double ParseNumber(const std::string& s) {
  if (s == "inf" || s == "+inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  return std::stod(s);
}

VectorXd ReadVector(std::istream& in, int size) {
  VectorXd v(size);
  std::string tok;
  for (int i = 0; i < size; ++i) {
    in >> tok;
    v(i) = ParseNumber(tok);
  }
  return v;
}

MatrixXd ReadTriplets(std::istream& in, int rows, int cols) {
  int nnz = 0;
  in >> nnz;
  MatrixXd m = MatrixXd::Zero(rows, cols);
  for (int k = 0; k < nnz; ++k) {
    int i, j;
    std::string v;
    in >> i >> j >> v;
    m(i, j) += ParseNumber(v);
  }
  return m;
}

MmProblem Load(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  MmProblem p;
  std::string key;
  while (in >> key) {
    if (key == "name") in >> p.name;
    else if (key == "n") in >> p.n;
    else if (key == "mc") in >> p.mc;
    else if (key == "r") { std::string v; in >> v; p.r = ParseNumber(v); }
    else if (key == "P") p.P = ReadTriplets(in, p.n, p.n);
    else if (key == "q") p.q = ReadVector(in, p.n);
    else if (key == "C") p.C = ReadTriplets(in, p.mc, p.n);
    else if (key == "l") p.l = ReadVector(in, p.mc);
    else if (key == "u") p.u = ReadVector(in, p.mc);
    else if (key == "lb") p.lb = ReadVector(in, p.n);
    else if (key == "ub") p.ub = ReadVector(in, p.n);
    else FAIL("unknown key " << key << " in " << path);
  }
  return p;
}

// Clp's QP solver (primal simplex with a quadratic objective) on the same data.
struct ClpAnswer {
  bool ok = false;
  double objective = 0.0;
};

template <class Model>
void LoadIntoClp(const MmProblem& p, Model& model) {
  model.setLogLevel(0);
  std::vector<int> rows, cols;
  std::vector<double> vals;
  for (int j = 0; j < p.n; ++j)
    for (int i = 0; i < p.mc; ++i)
      if (p.C(i, j) != 0.0) rows.push_back(i), cols.push_back(j), vals.push_back(p.C(i, j));
  CoinPackedMatrix Cm(true, rows.data(), cols.data(), vals.data(),
                      static_cast<CoinBigIndex>(vals.size()));
  Cm.setDimensions(p.mc, p.n);
  auto finite_or = [](double v) { return std::isfinite(v) ? v : (v > 0 ? COIN_DBL_MAX : -COIN_DBL_MAX); };
  std::vector<double> collb(p.n), colub(p.n), rowlb(p.mc), rowub(p.mc);
  for (int j = 0; j < p.n; ++j) collb[j] = finite_or(p.lb(j)), colub[j] = finite_or(p.ub(j));
  for (int i = 0; i < p.mc; ++i) rowlb[i] = finite_or(p.l(i)), rowub[i] = finite_or(p.u(i));
  model.loadProblem(Cm, collb.data(), colub.data(), p.q.data(), rowlb.data(), rowub.data());
  // Half (lower-triangle) quadratic matrix by columns; Clp's objective is q'x + 1/2 x'Px.
  std::vector<CoinBigIndex> start(p.n + 1, 0);
  std::vector<int> index;
  std::vector<double> element;
  for (int j = 0; j < p.n; ++j) {
    for (int i = j; i < p.n; ++i) {
      if (p.P(i, j) != 0.0) index.push_back(i), element.push_back(p.P(i, j));
    }
    start[j + 1] = static_cast<CoinBigIndex>(index.size());
  }
  model.loadQuadraticObjective(p.n, start.data(), index.data(), element.data());
}

// Clp's barrier (KKT factorisation) or its primal simplex for QPs.
ClpAnswer SolveWithClp(const MmProblem& p, bool barrier) {
  ClpAnswer a;
  if (barrier) {
    ClpInterior model;
    LoadIntoClp(p, model);
    ClpCholeskyBase* cholesky = new ClpCholeskyBase();  // owned by the model
    cholesky->setKKT(true);
    model.setCholesky(cholesky);
    model.primalDual();
    a.ok = model.status() == 0;
    a.objective = model.objectiveValue() + p.r;
  } else {
    ClpSimplex model;
    LoadIntoClp(p, model);
    model.primal();
    a.ok = model.status() == 0;
    a.objective = model.objectiveValue() + p.r;
  }
  return a;
}

// Problems the dense solver cannot bring to 1e-9 scaled residuals, with the reason. Filled from
// measured runs; see docs/qp.md.
const std::map<std::string, std::string>& KnownFailures() {
  static const std::map<std::string, std::string> failures = {};
  return failures;
}

// Objective values from CVXOPT 1.3 quoted in the data set's README, where CVXOPT said optimal.
const std::map<std::string, double>& CvxoptOptimal() {
  static const std::map<std::string, double> v = {
      {"DPKLO1", 0.37009621711427515}, {"DUAL1", 0.03501296573441933},
      {"DUAL2", 0.033733676122876914}, {"DUAL3", 0.1357558368766806},
      {"DUAL4", 0.7460908418022381},   {"DUALC1", 6155.250829465567},
      {"DUALC2", 3551.3076926705307},  {"DUALC5", 427.2323267802295},
      {"HS118", 664.8204500094713},
      {"HS21", -99.95999999999947},    {"HS268", 2.044871507678181e-07},
      {"HS35", 0.11111111112849947},   {"HS35MOD", 0.2500000001485425},
      {"HS51", 0.0},                   {"HS53", 4.093023255813955},
      {"HS76", -4.681818181757923},    {"LOTSCHD", 2398.4158914966984},
      {"QISRAEL", 25347837.789782587}, {"QPTEST", 4.371875000009406},
      {"S268", 2.044871507678181e-07}, {"TAME", 0.0},
      {"ZECEVIC2", -4.124999999998333}};
  return v;
}

// Problems where neither Clp method agrees with the other references, compared against the
// README's CVXOPT value instead (measured; see docs/qp.md).
const std::map<std::string, std::pair<double, std::string>>& ClpUnreliable() {
  static const std::map<std::string, std::pair<double, std::string>> v = {
      {"CVXQP1_S",
       {11590.718119858288,
        "Clp's barrier reports optimal 2.8e7x off and its primal simplex stops 3e-4 high"}}};
  return v;
}

std::vector<std::string> ProblemFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(STORK_MAROS_MESZAROS_DIR)) {
    if (e.path().extension() == ".qp") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("Maros-Meszaros problems are solved to 1e-9 residuals", "[unit][qp][maros_meszaros]") {
  const std::vector<std::string> files = ProblemFiles();
  REQUIRE(files.size() == 34);
  std::printf("%-10s %4s %4s %-10s %5s %6s %22s %9s %9s %9s %9s %9s %9s\n", "problem", "n", "mc",
              "status", "prox", "iters", "objective", "prim", "dual", "gap", "scaled",
              "clp_barr", "clp_prim");
  int solved = 0;
  int cross_checked = 0;
  for (const std::string& file : files) {
    const MmProblem p = Load(file);
    DenseQpSettings s;
    s.max_iterations = 100000;
    s.max_proximal_iterations = 20000;
    if (const char* e = std::getenv("MM_DEP")) s.dependency_tolerance = std::atof(e);
    if (const char* e = std::getenv("MM_RHO")) s.proximal_rho = std::atof(e);
    DenseQp qp(p.n, 0, p.mc, s);
    const DenseQpResult& r =
        qp.Solve(p.P, p.q, MatrixXd(0, p.n), VectorXd(0), p.C, p.l, p.u, p.lb, p.ub);
    const KktResiduals k = stork::qp::ComputeKktResiduals(p.P, p.q, MatrixXd(0, p.n), VectorXd(0),
                                                          p.C, p.l, p.u, p.lb, p.ub, r);
    const double objective = r.objective + p.r;
    const bool ok = r.status == Status::kOptimal && k.MaxScaled() <= 1e-9;
    // Relative objective differences to Clp's barrier and primal simplex (nan: Clp failed).
    double clp_rel[2] = {std::nan(""), std::nan("")};
    for (int method = 0; method < 2; ++method) {
      const ClpAnswer c = SolveWithClp(p, method == 0);
      if (c.ok) clp_rel[method] = std::abs(c.objective - objective) / (1.0 + std::abs(objective));
    }
    std::printf("%-10s %4d %4d %-10s %5d %6d %22.15g %9.2e %9.2e %9.2e %9.2e %9.2e %9.2e\n",
                p.name.c_str(), p.n, p.mc, ok ? "solved" : stork::qp::ToString(r.status),
                r.proximal_iterations, r.iterations, objective, k.primal,
                std::max({k.dual, k.dual_sign, k.complementarity}), k.gap, k.MaxScaled(),
                clp_rel[0], clp_rel[1]);
    const auto known = KnownFailures().find(p.name);
    INFO(p.name << ": status " << stork::qp::ToString(r.status) << ", scaled residual "
                << k.MaxScaled() << ", objective " << objective);
    if (known != KnownFailures().end()) {
      WARN(p.name << " is not solved to 1e-9: " << known->second);
      if (ok) WARN(p.name << " now passes: remove it from KnownFailures");
      continue;
    }
    CHECK(ok);
    if (!ok) continue;
    ++solved;
    const auto cv = CvxoptOptimal().find(p.name);
    if (cv != CvxoptOptimal().end()) {
      CHECK(std::abs(cv->second - objective) <= 1e-6 * (1.0 + std::abs(objective)));
    }
    // Cross-check: where Clp reports optimal, one of its two methods agrees to 1e-6 (both are
    // less accurate than the KKT certificate above; see docs/qp.md for where each one fails).
    const auto unreliable = ClpUnreliable().find(p.name);
    if (unreliable != ClpUnreliable().end()) {
      WARN(p.name << ": " << unreliable->second.second << "; checked against CVXOPT instead");
      CHECK(std::abs(unreliable->second.first - objective) <= 1e-6 * (1.0 + std::abs(objective)));
    } else if (!std::isnan(clp_rel[0]) || !std::isnan(clp_rel[1])) {
      ++cross_checked;
      CHECK(std::min(std::isnan(clp_rel[0]) ? 1.0 : clp_rel[0],
                     std::isnan(clp_rel[1]) ? 1.0 : clp_rel[1]) <= 1e-6);
    }
  }
  std::printf("solved %d of %zu; objective cross-checked against Clp on %d\n", solved,
              files.size(), cross_checked);
  CHECK(cross_checked >= 20);
}
