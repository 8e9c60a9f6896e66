// Times Pinocchio on the comparison's states (issue 6, bench/compare). Built twice by run.sh:
//
// - PIN_LIB defined: the wheel's libpinocchio_default as shipped (its explicit template
//   instantiations, PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION) and its URDF parser; compiled
//   without -march=native, as the library was. MODEL is a URDF file.
// - otherwise: header-only Pinocchio compiled here with -O3 -march=native. The model is rebuilt
//   from MODEL, a text dump of the model the wheel's URDF parser built (harness.py writes it),
//   because the wheel's parser and an AVX build of the headers cannot share a program.
//
//   pin_bench check MODEL STATES OUT
//   pin_bench time MODEL STATES BATCHES BATCH_MS
//
// STATES: a line `nv nstates`, a line of joint names, then q, v, tau per state in that order of
// joints. `check` writes M (full, symmetrised from crba's upper triangle), g
// (computeGeneralizedGravity), nle (nonLinearEffects) and qdd (aba) per state, in the states
// file's joint order. `time` prints `FUNC NS_PER_CALL` per function and batch:
// M = crba, G = computeGeneralizedGravity, NLE = nonLinearEffects, MGC = crba +
// nonLinearEffects, FD = aba (default conventions).

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#ifdef PIN_LIB
#include <pinocchio/parsers/urdf.hpp>
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace pinocchio;

static Model load_model(const std::string & path)
{
  Model model;
#ifdef PIN_LIB
  pinocchio::urdf::buildModel(path, model);
#else
  std::ifstream in(path);
  if (!in)
  {
    std::cerr << "cannot read " << path << "\n";
    std::exit(2);
  }
  std::string name, type;
  int parent;
  while (in >> name >> parent >> type)
  {
    double ax[3], R[9], p[3], mass, c[3], I[6];
    for (double & x : ax) in >> x;
    for (double & x : R) in >> x;
    for (double & x : p) in >> x;
    in >> mass;
    for (double & x : c) in >> x;
    for (double & x : I) in >> x;
    Eigen::Matrix3d rot;
    rot << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
    SE3 placement(rot, Eigen::Vector3d(p[0], p[1], p[2]));
    JointIndex id;
    if (type == "JointModelRX")
      id = model.addJoint(parent, JointModelRX(), placement, name);
    else if (type == "JointModelRY")
      id = model.addJoint(parent, JointModelRY(), placement, name);
    else if (type == "JointModelRZ")
      id = model.addJoint(parent, JointModelRZ(), placement, name);
    else if (type == "JointModelRevoluteUnaligned")
      id = model.addJoint(
        parent, JointModelRevoluteUnaligned(ax[0], ax[1], ax[2]), placement, name);
    else
    {
      std::cerr << "joint type " << type << " not handled\n";
      std::exit(2);
    }
    Eigen::Matrix3d inertia;
    inertia << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
    model.appendBodyToJoint(
      id, Inertia(mass, Eigen::Vector3d(c[0], c[1], c[2]), inertia), SE3::Identity());
  }
  model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
#endif
  return model;
}

struct States
{
  std::vector<Eigen::VectorXd> q, v, tau;
  std::vector<int> col; // column in the file of each of Pinocchio's velocity indices
  int nv = 0;
};

static States read_states(const Model & model, const std::string & path)
{
  std::ifstream in(path);
  if (!in)
  {
    std::cerr << "cannot read " << path << "\n";
    std::exit(2);
  }
  States s;
  int ns;
  in >> s.nv >> ns;
  if (s.nv != model.nv)
  {
    std::cerr << "states nv " << s.nv << " != model nv " << model.nv << "\n";
    std::exit(2);
  }
  std::vector<std::string> names(s.nv);
  for (auto & n : names) in >> n;
  // joint j of the file -> Pinocchio joint
  std::vector<JointIndex> jid(s.nv);
  s.col.assign(model.nv, -1);
  for (int j = 0; j < s.nv; ++j)
  {
    if (!model.existJointName(names[j]))
    {
      std::cerr << "joint " << names[j] << " not in the model\n";
      std::exit(2);
    }
    jid[j] = model.getJointId(names[j]);
    s.col[model.joints[jid[j]].idx_v()] = j;
  }
  for (int k = 0; k < ns; ++k)
  {
    std::vector<double> x(3 * s.nv);
    for (double & a : x) in >> a;
    Eigen::VectorXd q(model.nq), v(model.nv), tau(model.nv);
    for (int j = 0; j < s.nv; ++j)
    {
      const auto & jm = model.joints[jid[j]];
      if (jm.nq() == 2)
      {
        q[jm.idx_q()] = std::cos(x[j]);
        q[jm.idx_q() + 1] = std::sin(x[j]);
      }
      else
        q[jm.idx_q()] = x[j];
      v[jm.idx_v()] = x[s.nv + j];
      tau[jm.idx_v()] = x[2 * s.nv + j];
    }
    s.q.push_back(q);
    s.v.push_back(v);
    s.tau.push_back(tau);
  }
  return s;
}

static double sink = 0;

static double batch(const Model & model, Data & data, const States & s, int f, long iters)
{
  const size_t ns = s.q.size();
  size_t k = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < iters; ++i)
  {
    const Eigen::VectorXd & q = s.q[k];
    const Eigen::VectorXd & v = s.v[k];
    switch (f)
    {
    case 0:
      crba(model, data, q);
      sink += data.M(0, 0);
      break;
    case 1:
      computeGeneralizedGravity(model, data, q);
      sink += data.g[0];
      break;
    case 3:
      nonLinearEffects(model, data, q, v);
      sink += data.nle[0];
      break;
    case 4:
      crba(model, data, q);
      nonLinearEffects(model, data, q, v);
      sink += data.M(0, 0) + data.nle[0];
      break;
    case 5:
      aba(model, data, q, v, s.tau[k]);
      sink += data.ddq[0];
      break;
    }
    if (++k == ns) k = 0;
  }
  auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / double(iters);
}

int main(int argc, char ** argv)
{
  if (argc < 5)
  {
    std::cerr << "usage: pin_bench check MODEL STATES OUT | time MODEL STATES BATCHES BATCH_MS\n";
    return 2;
  }
  std::string mode = argv[1];
  Model model = load_model(argv[2]);
  Data data(model);
  States s = read_states(model, argv[3]);
  const int nv = model.nv;
  if (mode == "check")
  {
    std::ofstream out(argv[4]);
    out.precision(17);
    out << std::scientific;
    for (size_t k = 0; k < s.q.size(); ++k)
    {
      // file index i <-> Pinocchio index col^-1: build the inverse map
      std::vector<int> pidx(nv);
      for (int a = 0; a < nv; ++a) pidx[s.col[a]] = a;
      crba(model, data, s.q[k]);
      Eigen::MatrixXd M = data.M;
      M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
      out << "M";
      for (int i = 0; i < nv; ++i)
        for (int j = 0; j < nv; ++j) out << " " << M(pidx[i], pidx[j]);
      out << "\n";
      Eigen::VectorXd g = computeGeneralizedGravity(model, data, s.q[k]);
      out << "g";
      for (int i = 0; i < nv; ++i) out << " " << g[pidx[i]];
      out << "\n";
      Eigen::VectorXd nle = nonLinearEffects(model, data, s.q[k], s.v[k]);
      out << "nle";
      for (int i = 0; i < nv; ++i) out << " " << nle[pidx[i]];
      out << "\n";
      Eigen::VectorXd qdd = aba(model, data, s.q[k], s.v[k], s.tau[k]);
      out << "qdd";
      for (int i = 0; i < nv; ++i) out << " " << qdd[pidx[i]];
      out << "\n";
    }
    return 0;
  }
  if (mode != "time") return 2;
  const int batches = std::atoi(argv[4]);
  const double batch_ms = std::atof(argv[5]);
  const int funcs[] = {0, 1, 3, 4, 5};
  const char * names[] = {"M", "G", "C", "NLE", "MGC", "FD"};
  long iters[6] = {0};
  for (int f : funcs)
  {
    long n = 64;
    for (;;)
    {
      double t = batch(model, data, s, f, n) * double(n);
      if (t > 20e6)
      {
        iters[f] = std::max(1L, long(batch_ms * 1e6 / (t / double(n))));
        break;
      }
      n *= 2;
    }
  }
  for (int b = 0; b < batches; ++b)
    for (int f : funcs) std::printf("%s %.3f\n", names[f], batch(model, data, s, f, iters[f]));
  if (sink == 12345.678) std::printf("#\n");
  return 0;
}
