/* towopt_sim: run the generated scenario and write a CSV of the body's motion.
 * Built by `make` from the files `towopt codegen` wrote; needs only libc and libm. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "towopt_api.h"
#include "towopt_data.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: towopt_sim [--duration T] [--dt DT] [--every K] [--output FILE]\n"
          "Simulate the generated towopt scenario (" TOWOPT_SCENARIO_NAME ")\n"
          "from its steady straight tow and write a CSV with one row every K steps:\n"
          "  time [s], body x, y, z [m], body depth [m], roll, pitch, yaw [deg],\n"
          "  tension at the tow point [N], tension at the body [N] (end-force magnitudes),\n"
          "  the end forces' x, y, z components [N], the cable's declination at the tow\n"
          "  point and its azimuth relative to the course [deg].\n"
          "Defaults: T = %g s, DT = %g s, K = %d, FILE = standard output.\n"
          "Exit status 0 on success, 2 on bad arguments, 3 if a step fails (the CSV then\n"
          "holds every row up to the failure and the error names the time and residual).\n",
          TOWOPT_DURATION, TOWOPT_DT, TOWOPT_OUTPUT_EVERY);
}

static int number(const char *text, double *value) {
  char *end;
  *value = strtod(text, &end);
  return end != text && *end == '\0' && isfinite(*value) && *value > 0;
}

static void row(FILE *f, const towopt_sim *s) {
  double o[TOWOPT_N_OUTPUTS];
  const double deg = 180.0 / 3.14159265358979323846;
  int k;
  towopt_outputs(s, o);
  fprintf(f, "%.10g,%.12g,%.12g,%.12g,%.12g,%.10g,%.10g,%.10g", towopt_time(s), o[0], o[1], o[2],
          o[2], o[3] * deg, o[4] * deg, o[5] * deg);
  for (k = 6; k < 14; ++k) fprintf(f, ",%.10g", o[k]);
  fprintf(f, ",%.10g,%.10g\n", o[14] * deg, o[15] * deg);
}

int main(int argc, char **argv) {
  double duration = TOWOPT_DURATION, dt = TOWOPT_DT, every = TOWOPT_OUTPUT_EVERY;
  const char *output = NULL;
  FILE *f = stdout;
  long n, k, i;
  int status = TOWOPT_OK;
  towopt_sim *s;
  for (i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      usage(stdout);
      return 0;
    } else if (i + 1 < argc && !strcmp(argv[i], "--duration") && number(argv[i + 1], &duration)) {
      ++i;
    } else if (i + 1 < argc && !strcmp(argv[i], "--dt") && number(argv[i + 1], &dt)) {
      ++i;
    } else if (i + 1 < argc && !strcmp(argv[i], "--every") && number(argv[i + 1], &every)) {
      ++i;
    } else if (i + 1 < argc && !strcmp(argv[i], "--output")) {
      output = argv[++i];
    } else {
      fprintf(stderr, "towopt_sim: bad argument '%s' (numbers must be > 0)\n", argv[i]);
      usage(stderr);
      return 2;
    }
  }
  if (every != floor(every)) {
    fprintf(stderr, "towopt_sim: --every %g: must be a whole number of steps >= 1\n", every);
    return 2;
  }
  if (fabs((double)lround(duration / dt) * dt - duration) > 1e-9 * (duration > 1 ? duration : 1)) {
    fprintf(stderr, "towopt_sim: --duration %g is not a whole number of steps --dt %g\n",
            duration, dt);
    return 2;
  }
  if (output && !(f = fopen(output, "w"))) {
    fprintf(stderr, "towopt_sim: cannot write %s\n", output);
    return 2;
  }
  s = towopt_alloc();
  if (!s) {
    fprintf(stderr, "towopt_sim: out of memory\n");
    return 3;
  }
  n = lround(duration / dt);
  k = lround(every);
  fprintf(f, "time_s,body_x_m,body_y_m,body_z_m,body_depth_m,roll_deg,pitch_deg,yaw_deg,"
             "tension_tow_point_N,tension_body_N,tow_point_force_x_N,tow_point_force_y_N,"
             "tow_point_force_z_N,body_force_x_N,body_force_y_N,body_force_z_N,"
             "tow_point_declination_deg,tow_point_azimuth_deg\n");
  row(f, s);
  for (i = 1; i <= n; ++i) {
    status = towopt_step(s, dt);
    if (status != TOWOPT_OK) {
      fprintf(stderr, "towopt_sim: step failed at t = %.4f s: %s, |residual| = %.3e N\n",
              towopt_time(s),
              status == TOWOPT_PITCH_LIMIT ? "body pitch beyond 85 deg" : "Newton did not converge",
              towopt_residual(s));
      break;
    }
    if (i % k == 0 || i == n) row(f, s);
  }
  if (f != stdout) fclose(f);
  towopt_free(s);
  return status == TOWOPT_OK ? 0 : 3;
}
