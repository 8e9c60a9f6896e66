/* Times MuJoCo on the comparison's states (issue 6, bench/compare), against the wheel's
 * libmujoco.so.4.0.1 and its headers.
 *
 *   mj_bench check URDF STATES OUT
 *   mj_bench time URDF STATES BATCHES BATCH_MS
 *
 * URDF carries a <mujoco><compiler fusestatic="false" balanceinertia="false" .../></mujoco>
 * block (harness.py adds it), so that links and inertias are kept as written. STATES: a line
 * `nv nstates`, a line of joint names, then q, v, tau per state in that order of joints.
 *
 * What is timed, per call, each stage from qpos/qvel copied in (MuJoCo's smooth-dynamics
 * pipeline, without collision, constraints, actuation or passive forces):
 *   M   = mj_kinematics, mj_comPos, mj_crb, mj_fullM (dense M)
 *   G   = the same as NLE with qvel = 0 (MuJoCo has no separate gravity call)
 *   NLE = mj_kinematics, mj_comPos, mj_comVel, mj_rne(flg_acc = 0) -> C(q,v)v + g
 *   MGC = mj_kinematics, mj_comPos, mj_comVel, mj_crb, mj_fullM, mj_rne(0)
 *   FD  = mj_kinematics, mj_comPos, mj_comVel, mj_crb, mj_factorM, mj_rne(0), mj_solveM
 *         (qacc = M^-1 (tau - bias))
 * `check` writes M, g, nle and qdd per state, in the states file's joint order.
 */
#define _POSIX_C_SOURCE 199309L
#include <mujoco/mujoco.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int nv, ns;
static double *Q, *V, *T;   /* ns x nv, in MuJoCo's qpos/dof order */
static int *col;            /* MuJoCo dof -> column in the file */
static double *fullM, *bias, *rhs, *zero;
static double sink;

static double now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e9 + t.tv_nsec;
}

static void read_states(const mjModel *m, const char *path) {
  FILE *f = fopen(path, "r");
  if (!f) { fprintf(stderr, "cannot read %s\n", path); exit(2); }
  if (fscanf(f, "%d %d", &nv, &ns) != 2 || nv != m->nv) {
    fprintf(stderr, "bad states header (model nv %d)\n", (int)m->nv); exit(2);
  }
  int *jnt = malloc(sizeof(int) * nv);
  col = malloc(sizeof(int) * nv);
  for (int j = 0; j < nv; j++) {
    char name[256];
    if (fscanf(f, "%255s", name) != 1) exit(2);
    jnt[j] = mj_name2id(m, mjOBJ_JOINT, name);
    if (jnt[j] < 0 || m->jnt_type[jnt[j]] != mjJNT_HINGE) {
      fprintf(stderr, "joint %s not a hinge of the model\n", name); exit(2);
    }
    col[m->jnt_dofadr[jnt[j]]] = j;
  }
  Q = malloc(sizeof(double) * ns * nv);
  V = malloc(sizeof(double) * ns * nv);
  T = malloc(sizeof(double) * ns * nv);
  for (int k = 0; k < ns; k++) {
    for (int part = 0; part < 3; part++)
      for (int j = 0; j < nv; j++) {
        double x;
        if (fscanf(f, "%lf", &x) != 1) exit(2);
        int adr = part == 0 ? m->jnt_qposadr[jnt[j]] : m->jnt_dofadr[jnt[j]];
        (part == 0 ? Q : part == 1 ? V : T)[k * nv + adr] = x;
      }
  }
  fclose(f);
  free(jnt);
}

static void load(mjData *d, int k, int with_vel) {
  memcpy(d->qpos, Q + k * nv, sizeof(double) * nv);
  memcpy(d->qvel, with_vel ? V + k * nv : zero, sizeof(double) * nv);
}

static void eval_M(const mjModel *m, mjData *d) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_fullM(m, d, fullM);
}

static void eval_bias(const mjModel *m, mjData *d) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mj_rne(m, d, 0, bias);
}

static void eval_MGC(const mjModel *m, mjData *d) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mj_crb(m, d);
  mj_fullM(m, d, fullM);
  mj_rne(m, d, 0, bias);
}

static void eval_FD(const mjModel *m, mjData *d, int k) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mj_crb(m, d);
  mj_factorM(m, d);
  mj_rne(m, d, 0, bias);
  const double *tau = T + k * nv;
  for (int i = 0; i < nv; i++) rhs[i] = tau[i] - bias[i];
  mj_solveM(m, d, d->qacc, rhs, 1);
}

static double batch(const mjModel *m, mjData *d, int f, long iters) {
  int k = 0;
  double t0 = now_ns();
  for (long i = 0; i < iters; i++) {
    switch (f) {
    case 0: load(d, k, 0); eval_M(m, d); sink += fullM[0]; break;
    case 1: load(d, k, 0); eval_bias(m, d); sink += bias[0]; break;
    case 3: load(d, k, 1); eval_bias(m, d); sink += bias[0]; break;
    case 4: load(d, k, 1); eval_MGC(m, d); sink += fullM[0] + bias[0]; break;
    case 5: load(d, k, 1); eval_FD(m, d, k); sink += d->qacc[0]; break;
    }
    if (++k == ns) k = 0;
  }
  return (now_ns() - t0) / (double)iters;
}

static void write_vec(FILE *o, const char *tag, const double *x) {
  /* x in MuJoCo's dof order -> file order */
  double *y = malloc(sizeof(double) * nv);
  for (int a = 0; a < nv; a++) y[col[a]] = x[a];
  fprintf(o, "%s", tag);
  for (int i = 0; i < nv; i++) fprintf(o, " %.17e", y[i]);
  fprintf(o, "\n");
  free(y);
}

int main(int argc, char **argv) {
  if (argc < 5) {
    fprintf(stderr, "usage: mj_bench check URDF STATES OUT | time URDF STATES BATCHES BATCH_MS\n");
    return 2;
  }
  char err[1000];
  mjModel *m = mj_loadXML(argv[2], NULL, err, sizeof(err));
  if (!m) { fprintf(stderr, "mj_loadXML: %s\n", err); return 2; }
  mjData *d = mj_makeData(m);
  read_states(m, argv[3]);
  fullM = calloc(nv * nv, sizeof(double));
  bias = calloc(nv, sizeof(double));
  rhs = calloc(nv, sizeof(double));
  zero = calloc(nv, sizeof(double));
  if (!strcmp(argv[1], "check")) {
    FILE *o = fopen(argv[4], "w");
    double *Mf = malloc(sizeof(double) * nv * nv);
    for (int k = 0; k < ns; k++) {
      load(d, k, 0);
      eval_M(m, d);
      for (int a = 0; a < nv; a++)
        for (int b = 0; b < nv; b++) Mf[col[a] * nv + col[b]] = fullM[a * nv + b];
      fprintf(o, "M");
      for (int i = 0; i < nv * nv; i++) fprintf(o, " %.17e", Mf[i]);
      fprintf(o, "\n");
      eval_bias(m, d);
      write_vec(o, "g", bias);
      load(d, k, 1);
      eval_bias(m, d);
      write_vec(o, "nle", bias);
      eval_FD(m, d, k);
      write_vec(o, "qdd", d->qacc);
    }
    fclose(o);
    return 0;
  }
  int batches = atoi(argv[4]);
  double batch_ms = atof(argv[5]);
  const int funcs[] = {0, 1, 3, 4, 5};
  const char *names[] = {"M", "G", "C", "NLE", "MGC", "FD"};
  long iters[6] = {0};
  for (int fi = 0; fi < 5; fi++) {
    int f = funcs[fi];
    long n = 64;
    for (;;) {
      double t = batch(m, d, f, n) * (double)n;
      if (t > 20e6) {
        iters[f] = (long)(batch_ms * 1e6 / (t / (double)n));
        if (iters[f] < 1) iters[f] = 1;
        break;
      }
      n *= 2;
    }
  }
  for (int b = 0; b < batches; b++)
    for (int fi = 0; fi < 5; fi++) printf("%s %.3f\n", names[funcs[fi]], batch(m, d, funcs[fi], iters[funcs[fi]]));
  if (sink == 12345.678) printf("#\n");
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
