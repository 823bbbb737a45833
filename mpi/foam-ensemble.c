/* foam-ensemble.c -- run one ensemble spec (the JSON of POST /v1/ensembles) under MPI and
 * print its result: the same bytes as the daemon's GET /v1/ensembles/{id}/result.
 *
 * For ensembles past one machine (10^4 network replicas on a cluster). It lives in mpi/
 * because it is the one program that needs MPI: CMake builds it only when MPI is found, and
 * nothing else links it. Each rank parses the spec (rank 0 reads it and broadcasts the text),
 * runs the contiguous block of replicas [R k / P, R (k + 1) / P) on --threads threads
 * (ensemble.h), and rank 0 gathers every block's raw rows in rank order, which is replica
 * order, and reduces them exactly as the daemon does: the output depends on the spec alone,
 * not on the number of ranks or threads.
 *
 *   mpirun -np 2 foam-ensemble [--threads N] [--csv | --reduced] [--timing] [--progress-fd N]
 *                              SPEC.json  (SPEC "-": stdin)
 *
 * --timing prints to stderr the wall time of the run and gather, replicas per second, and
 * the CPU seconds of every rank (the figures the scaling notes of docs/benchmarks.md use).
 *
 * --progress-fd N: every rank writes one JSON line to its descriptor N as it goes, for the
 * daemon that launched it (server/cluster.c): {"start":true,"ranks":P} from rank 0 once the
 * spec is read, then {"rank":k,"replica":r,"done":d,"rows":n} whenever a replica of rank k
 * has all its n recorded rows (d: that rank's replicas done so far). Each line is one
 * write(), so lines of different ranks and threads never mix. N = 2 (stderr) is the one a
 * launcher carries back from every node (mpirun and srun forward each rank's stderr).
 *
 * --reduced prints, instead of the JSON, the reduced result as exact numbers (C99 hex
 * floats), the form the daemon reads back and renders with its own copy of the spec:
 *   foam-ensemble-reduced 1 REPLICAS NTIMES NQ K VALUES INITIAL_CELLS
 * then mean, se (NTIMES x NQ each) and, when VALUES is 1 (paths), every replica's values,
 * one number a line, then "end". The normal output (JSON or CSV) is unchanged by it.
 *
 * Exit status: 0 done, 1 failure (a message on stderr), 2 bad usage or spec, 3 interrupted
 * (SIGINT/SIGTERM stop every replica within the models' cancel poll). */
#include <mpi.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "jsonensemble.h"

/* Spec size limits of this program (the daemon has its own settings). */
#define FE_MAX_SPEC_BYTES (16u << 20)
#define FE_MAX_TIMES 100000ULL
#define FE_MAX_POINTS 1000000000ULL

static atomic_bool interrupted;

static void on_signal(int sig)
{
    (void)sig;
    atomic_store(&interrupted, true);
}

typedef struct fe_opts {
    unsigned threads;
    bool csv, reduced, timing;
    int progress_fd; /* -1: none */
    const char *spec_path;
} fe_opts;

static int parse_args(int argc, char **argv, fe_opts *o)
{
    *o = (fe_opts){.threads = 1, .progress_fd = -1};
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
            char *end;
            unsigned long t = strtoul(argv[++i], &end, 10);
            if (*end || t < 1 || t > 1024) return -1;
            o->threads = (unsigned)t;
        } else if (strcmp(argv[i], "--progress-fd") == 0 && i + 1 < argc) {
            char *end;
            long fd = strtol(argv[++i], &end, 10);
            if (*end || fd < 1 || fd > 1023) return -1;
            o->progress_fd = (int)fd;
        } else if (strcmp(argv[i], "--csv") == 0) {
            o->csv = true;
        } else if (strcmp(argv[i], "--reduced") == 0) {
            o->reduced = true;
        } else if (strcmp(argv[i], "--timing") == 0) {
            o->timing = true;
        } else if (!o->spec_path && (argv[i][0] != '-' || strcmp(argv[i], "-") == 0)) {
            o->spec_path = argv[i];
        } else {
            return -1;
        }
    }
    return o->spec_path && !(o->csv && o->reduced) ? 0 : -1;
}

/* ---- the progress channel (--progress-fd) ---- */

typedef struct fe_progress {
    int fd, rank;
    size_t rows;
    uint64_t done;
    pthread_mutex_t lock; /* replicas of one rank end on several threads */
} fe_progress;

/* One whole line in one write (a short write or an error ends the channel, not the run). */
static void progress_line(fe_progress *p, const char *line, int n)
{
    if (p->fd < 0 || n <= 0) return;
    if (write(p->fd, line, (size_t)n) != (ssize_t)n) p->fd = -1;
}

static void on_replica(void *ctx, uint64_t r, const double *rows)
{
    (void)rows;
    fe_progress *p = ctx;
    char line[160];
    pthread_mutex_lock(&p->lock);
    p->done++;
    int n =
        snprintf(line, sizeof line, "{\"rank\":%d,\"replica\":%llu,\"done\":%llu,\"rows\":%zu}\n",
                 p->rank, (unsigned long long)r, (unsigned long long)p->done, p->rows);
    progress_line(p, line, n);
    pthread_mutex_unlock(&p->lock);
}

/* Rank 0 reads the spec file; every rank gets the text. NULL (on every rank) on failure. */
static char *spec_text(const char *path, int rank)
{
    long n = -1;
    char *text = NULL;
    if (rank == 0) {
        FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
        text = f ? malloc(FE_MAX_SPEC_BYTES + 1) : NULL;
        if (text) {
            size_t got = fread(text, 1, FE_MAX_SPEC_BYTES + 1, f);
            n = got <= FE_MAX_SPEC_BYTES && !ferror(f) ? (long)got : -1;
        }
        if (f && f != stdin) fclose(f);
        if (n < 0) fprintf(stderr, "foam-ensemble: cannot read %s (or over 16 MiB)\n", path);
    }
    MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    if (n < 0) {
        free(text);
        return NULL;
    }
    if (rank != 0) text = malloc((size_t)n + 1);
    if (!text) MPI_Abort(MPI_COMM_WORLD, 1);
    MPI_Bcast(text, (int)n, MPI_CHAR, 0, MPI_COMM_WORLD);
    text[n] = '\0';
    return text;
}

/* Parse the spec the way the daemon does, then this program's own rules. */
static int parse_spec(const char *text, ensj_spec *s, int rank)
{
    json_error_t je;
    json_t *body = json_loads(text, JSON_REJECT_DUPLICATES, &je);
    if (!body) {
        if (rank == 0) fprintf(stderr, "foam-ensemble: the spec is not JSON: %s\n", je.text);
        return -1;
    }
    ensj_limits lim = {ENS_REPLICAS_MAX, FE_MAX_TIMES, FE_MAX_POINTS};
    ensj_error e;
    int rc = ensj_parse(body, &lim, s, &e);
    json_decref(body);
    if (rc) {
        if (rank == 0) fprintf(stderr, "foam-ensemble: %s (%s)\n", e.msg, e.type);
        return -1;
    }
    if (!s->has_seed || s->spec.params.cells > s->spec.cls->max_cells_ceiling) {
        if (rank == 0)
            fprintf(stderr, "foam-ensemble: %s\n",
                    !s->has_seed ? "'seed' is required (a batch run must be reproducible)"
                                 : "'cells' exceeds the model's largest limit");
        ensj_spec_free(s);
        return -1;
    }
    return 0;
}

/* Run this rank's block; rank 0 returns every row (NULL elsewhere). rc is agreed by all. */
static double *run_and_gather(ensj_spec *s, int rank, int size, int *status)
{
    uint64_t R = s->spec.replicas;
    size_t len = ens_row_len(&s->spec);
    uint64_t r0 = R * (uint64_t)rank / (uint64_t)size, r1 = R * (uint64_t)(rank + 1) / size;
    double *mine = malloc(((r1 - r0) ? (r1 - r0) : 1) * len * sizeof *mine);
    model_error err = {0};
    bool cancelled = false;
    int rc = mine ? ens_run(&s->spec, r0, r1, mine, &cancelled, &err) : MODEL_ENOMEM;
    if (rc) fprintf(stderr, "foam-ensemble: rank %d: %s\n", rank, mine ? err.msg : "no memory");
    int local = rc ? 1 : cancelled ? 3 : 0;
    MPI_Allreduce(&local, status, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    double *all = NULL;
    int *counts = NULL, *displs = NULL;
    if (*status == 0) {
        if ((double)R * (double)len > 2147483647.0) {
            if (rank == 0) fprintf(stderr, "foam-ensemble: over 2^31 doubles to gather\n");
            *status = 1;
        } else if (rank == 0) {
            all = malloc((size_t)R * len * sizeof *all);
            counts = malloc((size_t)size * sizeof *counts);
            displs = malloc((size_t)size * sizeof *displs);
            if (!all || !counts || !displs) MPI_Abort(MPI_COMM_WORLD, 1);
            for (int k = 0; k < size; k++) {
                uint64_t a = R * (uint64_t)k / size, b = R * (uint64_t)(k + 1) / size;
                counts[k] = (int)((b - a) * len);
                displs[k] = (int)(a * len);
            }
        }
    }
    if (*status == 0)
        MPI_Gatherv(mine, (int)((r1 - r0) * len), MPI_DOUBLE, all, counts, displs, MPI_DOUBLE, 0,
                    MPI_COMM_WORLD);
    free(counts);
    free(displs);
    free(mine);
    return all;
}

/* The reduced result as exact text (--reduced): the header line, the numbers, "end". */
static int write_reduced(const ens_result *r)
{
    size_t n = r->ntimes * r->nq;
    printf("foam-ensemble-reduced 1 %llu %zu %zu %u %d %a\n", (unsigned long long)r->replicas,
           r->ntimes, r->nq, r->kmax, r->values != NULL, r->initial_cells);
    for (size_t i = 0; i < n; i++)
        printf("%a\n", r->mean[i]);
    for (size_t i = 0; i < n; i++)
        printf("%a\n", r->se[i]);
    for (size_t i = 0; r->values && i < (size_t)r->replicas * n; i++)
        printf("%a\n", r->values[i]);
    printf("end\n");
    return ferror(stdout) || fflush(stdout) ? 1 : 0;
}

static int write_result(const ensj_spec *s, const double *rows, bool csv, bool reduced)
{
    ens_result res;
    model_error err;
    if (ens_reduce(&s->spec, rows, s->paths && !csv, &res, &err)) {
        fprintf(stderr, "foam-ensemble: %s\n", err.msg);
        return 1;
    }
    if (reduced) {
        int rc = write_reduced(&res);
        ens_result_free(&res);
        return rc;
    }
    size_t len = 0;
    char *text = ensj_render(s, &res, csv, &len);
    ens_result_free(&res);
    if (!text) return 1;
    int ok = fwrite(text, 1, len, stdout) == len && fflush(stdout) == 0;
    free(text);
    return ok ? 0 : 1;
}

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Rank 0 prints the run's wall time, replicas/s and every rank's CPU seconds. */
static void report_timing(const ensj_spec *s, double wall, int rank, int size, unsigned threads)
{
    double cpu = cpu_seconds(), *all = rank == 0 ? malloc((size_t)size * sizeof *all) : NULL;
    MPI_Gather(&cpu, 1, MPI_DOUBLE, all, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (rank != 0) return;
    double sum = 0;
    for (int k = 0; k < size; k++)
        sum += all ? all[k] : 0;
    fprintf(stderr,
            "foam-ensemble: %d ranks x %u threads, %llu replicas: wall %.3f s, %.2f replicas/s, "
            "CPU %.3f s in all (%.3f s per replica)\n",
            size, threads, (unsigned long long)s->spec.replicas, wall,
            (double)s->spec.replicas / wall, sum, sum / (double)s->spec.replicas);
    free(all);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    fe_opts o;
    if (parse_args(argc, argv, &o)) {
        if (rank == 0)
            fprintf(stderr, "usage: mpirun -np P foam-ensemble [--threads N] [--csv | --reduced] "
                            "[--timing] [--progress-fd N] SPEC.json\n");
        MPI_Finalize();
        return 2;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    char *text = spec_text(o.spec_path, rank);
    ensj_spec s;
    int status = text ? 0 : 2;
    if (text && parse_spec(text, &s, rank)) status = 2;
    free(text);
    fe_progress prog = {.fd = o.progress_fd, .rank = rank};
    pthread_mutex_init(&prog.lock, NULL);
    if (status == 0) {
        s.spec.threads = o.threads;
        s.spec.max_cells = s.spec.cls->max_cells_ceiling;
        s.spec.cancel = &interrupted;
        if (prog.fd >= 0) {
            prog.rows = s.spec.ntimes;
            s.spec.on_replica = on_replica;
            s.spec.ctx = &prog;
            char line[64];
            if (rank == 0)
                progress_line(&prog, line,
                              snprintf(line, sizeof line, "{\"start\":true,\"ranks\":%d}\n", size));
        }
        MPI_Barrier(MPI_COMM_WORLD);
        double t0 = MPI_Wtime();
        double *rows = run_and_gather(&s, rank, size, &status);
        if (o.timing && status == 0) report_timing(&s, MPI_Wtime() - t0, rank, size, o.threads);
        if (status == 0 && rank == 0) status = write_result(&s, rows, o.csv, o.reduced);
        if (status == 3 && rank == 0) fprintf(stderr, "foam-ensemble: interrupted\n");
        free(rows);
        ensj_spec_free(&s);
    }
    pthread_mutex_destroy(&prog.lock);
    MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
    return status;
}
