/* cluster.c -- cluster.h: write the spec, start the launcher, follow its pipes, read the
 * reduced result, end and reap it.
 *
 * One thread per job (the caller's) polls both pipes of the launcher every 50 ms: stderr in
 * lines (progress, or the last message kept for a failure), stdout into a buffer bounded by
 * the size of the reduced result the spec implies. Descriptors are made close-on-exec under
 * one lock, so a job started at the same time on another thread never inherits this one's
 * pipe ends (which would hold them open after this launcher ends). */
#include "cluster.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the command ---- */

typedef struct cl_argv {
    char *v[CL_MAX_ARGS + 8];
    char words[CL_MAX_ARGS][256];
    int n;
} cl_argv;

/* Split launcher at blanks into a->words, {ranks} replaced by ranks. */
static int split(const char *launcher, unsigned ranks, cl_argv *a, char *err, size_t errlen)
{
    a->n = 0;
    for (const char *p = launcher; *p;) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p) break;
        if (a->n == CL_MAX_ARGS) {
            snprintf(err, errlen, "cluster-launcher has over %d words", CL_MAX_ARGS);
            return -1;
        }
        char *w = a->words[a->n];
        size_t k = 0;
        while (*p && *p != ' ' && *p != '\t') {
            if (strncmp(p, "{ranks}", 7) == 0) {
                int m = snprintf(w + k, sizeof a->words[0] - k, "%u", ranks);
                k += m > 0 ? (size_t)m : 0;
                p += 7;
            } else {
                if (k < sizeof a->words[0]) w[k++] = *p;
                p++;
            }
            if (k >= sizeof a->words[0] - 1) {
                snprintf(err, errlen, "a word of cluster-launcher is over 255 bytes");
                return -1;
            }
        }
        w[k] = '\0';
        a->v[a->n] = w;
        a->n++;
    }
    if (a->n == 0) {
        snprintf(err, errlen, "cluster-launcher is empty");
        return -1;
    }
    return 0;
}

/* foam-ensemble's path: the setting, or the file beside this executable. */
static int program_path(const srv_config *cfg, char *out, size_t cap)
{
    if (cfg->cluster_program[0])
        return snprintf(out, cap, "%s", cfg->cluster_program) < (int)cap ? 0 : -1;
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return -1;
    self[n] = '\0';
    char *slash = strrchr(self, '/');
    if (slash) *slash = '\0';
    return snprintf(out, cap, "%s/foam-ensemble", self) < (int)cap ? 0 : -1;
}

/* ---- the work directory and the spec file ---- */

/* Spec files left in dir are jobs a daemon was running when it was killed (a job removes its
 * own when it ends, and a daemon that stops ends its jobs first): say so, and remove them. */
static void forget_stale(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *de;
    while (d && (de = readdir(d))) {
        size_t n = strlen(de->d_name);
        if (n < 6 || strcmp(de->d_name + n - 5, ".json") != 0) continue;
        fprintf(stderr,
                "foamd: cluster ensemble %.*s was running when foamd was last killed; it is not "
                "followed again (its launcher ends when it loses foamd's pipes)\n",
                (int)(n - 5), de->d_name);
        char path[4200];
        snprintf(path, sizeof path, "%s/%s", dir, de->d_name);
        unlink(path);
    }
    if (d) closedir(d);
}

int cl_workdir_open(const srv_config *cfg, char *dir, size_t cap, bool *is_private, char *err,
                    size_t errlen)
{
    *is_private = !cfg->data_dir[0];
    if (!*is_private) {
        if (snprintf(dir, cap, "%s/cluster", cfg->data_dir) >= (int)cap) {
            snprintf(err, errlen, "data-dir is too long");
            return -1;
        }
        if (mkdir(dir, 0700) && errno != EEXIST) {
            snprintf(err, errlen, "cannot make %s: %s", dir, strerror(errno));
            return -1;
        }
        forget_stale(dir);
        return 0;
    }
    const char *tmp = getenv("TMPDIR");
    if (snprintf(dir, cap, "%s/foamd-cluster-XXXXXX", tmp && *tmp ? tmp : "/tmp") >= (int)cap ||
        !mkdtemp(dir)) {
        snprintf(err, errlen, "cannot make a private directory for cluster specs: %s",
                 strerror(errno));
        return -1;
    }
    return 0;
}

void cl_workdir_close(const char *dir, bool is_private)
{
    if (!is_private || !dir[0]) return;
    rmdir(dir); /* the jobs remove their own files */
}

/* The spec as foam-ensemble reads it: the body as received with the seed in force. */
static int write_spec(const ensj_spec *spec, const char *path, char *err, size_t errlen)
{
    json_t *body = json_deep_copy(spec->body);
    if (body) json_object_set_new(body, "seed", json_integer((json_int_t)spec->spec.params.seed));
    int fd = body ? open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600) : -1;
    int rc = fd >= 0 && json_dumpfd(body, fd, JSON_COMPACT | JSON_REAL_PRECISION(17)) == 0 ? 0 : -1;
    if (fd >= 0 && close(fd)) rc = -1;
    json_decref(body);
    if (rc) snprintf(err, errlen, "cannot write the spec file %s: %s", path, strerror(errno));
    return rc;
}

/* ---- starting the launcher ---- */

static pthread_mutex_t spawn_lock = PTHREAD_MUTEX_INITIALIZER;

static int cloexec_pipe(int p[2])
{
    if (pipe(p)) return -1;
    for (int i = 0; i < 2; i++)
        if (fcntl(p[i], F_SETFD, FD_CLOEXEC) || fcntl(p[i], F_SETFL, O_NONBLOCK)) {
            close(p[0]);
            close(p[1]);
            return -1;
        }
    return 0;
}

/* Start argv in a new process group, stdin from /dev/null, stdout and stderr to the pipes.
 * Signals ignored or blocked here are back to their defaults in the child. */
static pid_t spawn(char **argv, int *out_fd, int *err_fd, char *err, size_t errlen)
{
    int po[2] = {-1, -1}, pe[2] = {-1, -1};
    pid_t pid = -1;
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    sigdelset(&all, SIGKILL);
    sigdelset(&all, SIGSTOP);
    posix_spawn_file_actions_init(&fa);
    posix_spawnattr_init(&at);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK |
                                      POSIX_SPAWN_SETSIGDEF);
    posix_spawnattr_setpgroup(&at, 0);
    posix_spawnattr_setsigmask(&at, &none);
    posix_spawnattr_setsigdefault(&at, &all);
    pthread_mutex_lock(&spawn_lock);
    int rc = -1;
    if (cloexec_pipe(po) == 0 && cloexec_pipe(pe) == 0) {
        posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
        posix_spawn_file_actions_adddup2(&fa, po[1], 1);
        posix_spawn_file_actions_adddup2(&fa, pe[1], 2);
        rc = posix_spawnp(&pid, argv[0], &fa, &at, argv, environ);
        if (rc) snprintf(err, errlen, "cannot start '%s': %s", argv[0], strerror(rc));
    } else {
        snprintf(err, errlen, "no pipe for the launcher: %s", strerror(errno));
    }
    pthread_mutex_unlock(&spawn_lock);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    if (po[1] >= 0) close(po[1]);
    if (pe[1] >= 0) close(pe[1]);
    if (rc) {
        if (po[0] >= 0) close(po[0]);
        if (pe[0] >= 0) close(pe[0]);
        return -1;
    }
    *out_fd = po[0];
    *err_fd = pe[0];
    return pid;
}

/* ---- following it ---- */

typedef struct follow {
    const cl_job *job;
    char *out; /* stdout: the reduced result */
    size_t out_len, out_cap, out_max;
    bool out_over;
    char line[4096]; /* the stderr line being read */
    size_t line_len;
    char last_msg[200]; /* the last stderr line that was not progress */
} follow;

static void on_line(follow *f, char *s)
{
    if (s[0] == '{') {
        json_t *o = json_loads(s, 0, NULL);
        json_t *rows = json_object_get(o, "rows");
        bool progress = json_is_integer(json_object_get(o, "replica")) && json_is_integer(rows);
        if (progress && f->job->on_replica)
            f->job->on_replica(f->job->ctx, (uint64_t)json_integer_value(rows));
        else if (json_is_true(json_object_get(o, "start")) && f->job->on_start)
            f->job->on_start(f->job->ctx);
        bool known = progress || json_object_get(o, "start");
        json_decref(o);
        if (known) return;
    }
    if (s[0]) snprintf(f->last_msg, sizeof f->last_msg, "%s", s);
}

/* Read what fd has now; false at its end (or an error). */
static bool read_err(follow *f, int fd)
{
    char buf[4096];
    ssize_t n = read(fd, buf, sizeof buf);
    if (n < 0) return errno == EAGAIN || errno == EINTR;
    if (n == 0) {
        if (f->line_len) {
            f->line[f->line_len] = '\0';
            on_line(f, f->line);
            f->line_len = 0;
        }
        return false;
    }
    for (ssize_t i = 0; i < n; i++) {
        if (buf[i] == '\n' || f->line_len == sizeof f->line - 1) {
            f->line[f->line_len] = '\0';
            on_line(f, f->line);
            f->line_len = 0;
            if (buf[i] == '\n') continue;
        }
        f->line[f->line_len++] = buf[i];
    }
    return true;
}

static bool read_out(follow *f, int fd)
{
    char buf[65536];
    ssize_t n = read(fd, buf, sizeof buf);
    if (n < 0) return errno == EAGAIN || errno == EINTR;
    if (n == 0) return false;
    if (f->out_len + (size_t)n > f->out_max) {
        f->out_over = true;
        return true; /* keep draining, so the launcher is not blocked on a full pipe */
    }
    if (f->out_len + (size_t)n + 1 > f->out_cap) {
        size_t cap = f->out_cap ? f->out_cap : 65536;
        while (cap < f->out_len + (size_t)n + 1)
            cap *= 2;
        char *p = realloc(f->out, cap);
        if (!p) {
            f->out_over = true;
            return true;
        }
        f->out = p;
        f->out_cap = cap;
    }
    memcpy(f->out + f->out_len, buf, (size_t)n);
    f->out_len += (size_t)n;
    f->out[f->out_len] = '\0';
    return true;
}

/* Follow pid until it is reaped and its pipes end; signal its group on a cancel. Returns
 * its wait status; *signalled tells whether this side asked it to stop. */
static int follow_job(follow *f, pid_t pid, int out_fd, int err_fd, bool *signalled)
{
    const cl_job *job = f->job;
    struct pollfd pf[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
    bool open_out = true, open_err = true, reaped = false, killed = false;
    int status = 0;
    double kill_at = 0, exited_at = 0;
    *signalled = false;
    while (open_out || open_err || !reaped) {
        pf[0].fd = open_out ? out_fd : -1;
        pf[1].fd = open_err ? err_fd : -1;
        if (poll(pf, 2, 50) > 0) {
            if (open_out && pf[0].revents) open_out = read_out(f, out_fd);
            if (open_err && pf[1].revents) open_err = read_err(f, err_fd);
        }
        double t = now_s();
        if (!reaped && waitpid(pid, &status, WNOHANG) == pid) {
            reaped = true;
            exited_at = t;
        }
        bool stop = (job->cancel && atomic_load(job->cancel)) || f->out_over;
        if (stop && !*signalled && !reaped) {
            *signalled = true;
            kill(-pid, SIGTERM);
            kill_at = t + (double)job->cfg->cluster_grace_ms / 1000.0;
        }
        if (*signalled && !killed && !reaped && t >= kill_at) {
            killed = true;
            kill(-pid, SIGKILL);
        }
        /* the launcher is gone but something of its group still holds a pipe: end them */
        if (reaped && (open_out || open_err) && t - exited_at > 2.0) {
            if (!killed) kill(-pid, SIGKILL);
            killed = true;
            if (t - exited_at > 4.0) break;
        }
    }
    return status;
}

/* ---- the reduced result ---- */

static int parse_reduced(const ensj_spec *spec, char *text, ens_result *out)
{
    const ens_spec *s = &spec->spec;
    unsigned long long R;
    size_t T, Q;
    unsigned K;
    int values, used = 0;
    char cells[64];
    if (sscanf(text, "foam-ensemble-reduced 1 %llu %zu %zu %u %d %63s%n", &R, &T, &Q, &K, &values,
               cells, &used) != 6)
        return -1;
    if (R != s->replicas || T != s->ntimes || Q != ens_spec_nq(s) || K != s->kmax ||
        values != (spec->paths ? 1 : 0))
        return -1;
    size_t n = T * Q, nv = values ? (size_t)R * n : 0;
    *out = (ens_result){.replicas = R, .ntimes = T, .nq = Q, .kmax = K};
    out->initial_cells = strtod(cells, NULL);
    out->mean = malloc(n * sizeof(double));
    out->se = malloc(n * sizeof(double));
    out->values = nv ? malloc(nv * sizeof(double)) : NULL;
    if (!out->mean || !out->se || (nv && !out->values)) {
        ens_result_free(out);
        return -1;
    }
    char *p = text + used;
    for (size_t i = 0; i < 2 * n + nv; i++) {
        char *end;
        double x = strtod(p, &end);
        if (end == p) {
            ens_result_free(out);
            return -1;
        }
        p = end;
        if (i < n)
            out->mean[i] = x;
        else if (i < 2 * n)
            out->se[i - n] = x;
        else
            out->values[i - 2 * n] = x;
    }
    while (*p == '\n' || *p == ' ')
        p++;
    if (strcmp(p, "end\n") != 0) {
        ens_result_free(out);
        return -1;
    }
    return 0;
}

/* Bytes of the reduced text at most: about 26 a number, and the header. */
static size_t reduced_max(const ensj_spec *spec)
{
    const ens_spec *s = &spec->spec;
    double n = (double)s->ntimes * (double)ens_spec_nq(s) *
               (2.0 + (spec->paths ? (double)s->replicas : 0.0));
    double b = 26.0 * n + 4096;
    return b >= (double)(SIZE_MAX / 2) ? SIZE_MAX / 2 : (size_t)b;
}

/* The outcome from the wait status and what was read. */
static cl_outcome outcome(const ensj_spec *spec, follow *f, int status, bool signalled,
                          ens_result *out, char *err, size_t errlen)
{
    const char *msg = f->last_msg[0] ? f->last_msg : "no message";
    if (f->out_over) {
        snprintf(err, errlen, "the launcher wrote more than the %zu bytes of a result", f->out_max);
        return CL_FAILED;
    }
    if (signalled) return CL_CANCELLED;
    if (WIFSIGNALED(status)) {
        snprintf(err, errlen, "the launcher was killed by signal %d (%s)", WTERMSIG(status), msg);
        return CL_FAILED;
    }
    int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code != 0) {
        snprintf(err, errlen, "the launcher exited with status %d (%s)", code, msg);
        return CL_FAILED;
    }
    if (!f->out || parse_reduced(spec, f->out, out)) {
        snprintf(err, errlen, "the launcher ended without foam-ensemble's result (%s)", msg);
        return CL_FAILED;
    }
    return CL_DONE;
}

cl_outcome cl_run(const cl_job *job, const ensj_spec *spec, ens_result *out, char *err,
                  size_t errlen)
{
    cl_argv *a = malloc(sizeof *a);
    follow *f = calloc(1, sizeof *f);
    char spec_path[4096 + 64], prog[4096];
    cl_outcome rc = CL_FAILED;
    if (!a || !f) {
        snprintf(err, errlen, "out of memory");
        goto done;
    }
    if (split(job->cfg->cluster_launcher, job->ranks, a, err, errlen)) goto done;
    if (program_path(job->cfg, prog, sizeof prog)) {
        snprintf(err, errlen, "cannot find foam-ensemble (set cluster-program)");
        goto done;
    }
    snprintf(spec_path, sizeof spec_path, "%s/%s.json", job->workdir, job->id);
    if (write_spec(spec, spec_path, err, errlen)) goto done;
    char *tail[] = {prog, "--progress-fd", "2", "--reduced", spec_path, NULL};
    for (size_t i = 0; i < sizeof tail / sizeof tail[0]; i++)
        a->v[a->n + i] = tail[i];
    int out_fd, err_fd;
    pid_t pid = spawn(a->v, &out_fd, &err_fd, err, errlen);
    if (pid > 0) {
        f->job = job;
        f->out_max = reduced_max(spec);
        bool signalled;
        int status = follow_job(f, pid, out_fd, err_fd, &signalled);
        close(out_fd);
        close(err_fd);
        rc = outcome(spec, f, status, signalled, out, err, errlen);
    }
    unlink(spec_path);
done:
    if (f) free(f->out);
    free(f);
    free(a);
    return rc;
}
