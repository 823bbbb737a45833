/* cluster.h -- one ensemble run by foam-ensemble through the administrator's launcher
 * (--cluster-launcher, e.g. "mpirun -np {ranks}" or "srun -n {ranks}"), followed to its end.
 *
 * The daemon's ensembles past one machine: the spec goes to a file in the work directory,
 * the launcher is started without a shell (its setting split at blanks, {ranks} replaced,
 * then foam-ensemble's path, --progress-fd 2 --reduced and the spec file), in a process group
 * of its own. Its stderr carries every rank's progress lines (foam-ensemble.c) and any
 * message; its stdout the reduced result as exact numbers, which the caller renders with its
 * own copy of the spec, so the bytes equal a local run's. A cancel sends SIGTERM to the
 * launcher's group (mpirun and srun pass it on to the ranks), SIGKILL after
 * --cluster-grace-ms. The child is always reaped before cl_run returns.
 *
 * Nothing here knows the ensemble table: ensemble_run.c calls cl_run on a thread of its own
 * per cluster ensemble and turns the callbacks into its state and events. */
#ifndef FOAMD_CLUSTER_H
#define FOAMD_CLUSTER_H

#include "config.h"
#include "jsonensemble.h"

#include <stdatomic.h>

/* Most words of the launcher setting (each under 256 bytes); more fails the job, saying so. */
#define CL_MAX_ARGS 64

/* The directory spec files go to: DIR/cluster under --data-dir, else a new private
 * directory under $TMPDIR (or /tmp), made 0700. 0, or -1 with a message. cl_workdir_close
 * removes a private one (with what is left in it). */
int cl_workdir_open(const srv_config *cfg, char *dir, size_t cap, bool *is_private, char *err,
                    size_t errlen);
void cl_workdir_close(const char *dir, bool is_private);

typedef struct cl_job {
    const srv_config *cfg;
    const char *workdir;
    const char *id; /* names the spec file: ID.json */
    unsigned ranks;
    const atomic_bool *cancel; /* polled every 50 ms */
    /* called on the calling thread: foam-ensemble has started (its first line), and a
     * replica of any rank has all its rows */
    void (*on_start)(void *ctx);
    void (*on_replica)(void *ctx, uint64_t rows);
    void *ctx;
} cl_job;

typedef enum { CL_DONE = 0, CL_FAILED, CL_CANCELLED } cl_outcome;

/* Run spec (its seed set) through the launcher and wait for the end. CL_DONE fills *out
 * (ens_result_free it; values when the spec asks for paths); CL_FAILED writes why in err. */
cl_outcome cl_run(const cl_job *job, const ensj_spec *spec, ens_result *out, char *err,
                  size_t errlen);

#endif
