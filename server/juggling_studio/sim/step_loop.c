/* The controller's per-step loop of sim/controller.py (ComputedTorque.run) in C.

   Why: in Python each 1 ms step costs ~9 us of interpreter and numpy calls around MuJoCo's own work,
   a third of the physics itself. The arithmetic is the Python loop's, operation for operation and in the
   same order (built with -ffp-contract=off, so no fused multiply-add), so both give bit-identical states.

   tau = M(q) (ff - (kp q + kd qd)) + bias - passive,   ff = qdd_ref + kp q_ref + kd qd_ref (per row)  */
#include <math.h>
#include <string.h>
#include <mujoco/mujoco.h>

/* Runs n steps. ff, q_ref: n x nj rows; vec, res: nv scratch (vec zero off the arm dofs);
   record: n x nu controls or NULL; worst: in/out largest |q - q_ref| when track != 0.
   Returns the number of steps run. */
int js_run_block(const mjModel* m, mjData* d, const double* ff, const double* q_ref, int n, int nj,
                 double kp, double kd, int qpos0, int dof0, int act0, double* vec, double* res,
                 double* record, int track, double* worst) {
  double* q = d->qpos + qpos0;
  double* qd = d->qvel + dof0;
  double* bias = d->qfrc_bias + dof0;
  double* passive = d->qfrc_passive + dof0;
  double* ctrl = d->ctrl + act0;
  double* v = vec + dof0;
  double* r = res + dof0;
  double w = *worst;
  for (int i = 0; i < n; i++) {
    const double* f = ff + (size_t)i * nj;
    mj_step1(m, d);
    for (int j = 0; j < nj; j++) {
      double a = q[j] * kp;
      double b = qd[j] * kd;
      double s = a + b;
      v[j] = f[j] - s;
    }
    mj_mulM(m, d, res, vec);
    for (int j = 0; j < nj; j++) {
      double c = r[j] + bias[j];
      ctrl[j] = c - passive[j];
    }
    if (track) {
      const double* qr = q_ref + (size_t)i * nj;
      for (int j = 0; j < nj; j++) {
        double e = fabs(q[j] - qr[j]);
        if (e > w) w = e;
      }
    }
    if (record) memcpy(record + (size_t)i * m->nu, d->ctrl, sizeof(double) * m->nu);
    mj_step2(m, d);
  }
  *worst = w;
  return n;
}
