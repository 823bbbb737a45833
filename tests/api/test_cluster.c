/* test_cluster.c -- cluster ensembles (server/cluster.c) against a real foamd whose
 * --cluster-launcher is this machine's mpirun (-np 2, --oversubscribe, as root): the result
 * (JSON and CSV) equals a local run's bytes; the state says where and how many ranks, and
 * counts every replica; cancel and DELETE end every rank and leave no child; the limits
 * (ranks, per user) and a launcher that fails; a daemon stopped or killed mid-job takes the
 * job with it. Without a launcher "where": "cluster" is a 422.
 *
 * A skip (77) when foam-ensemble is not built (CMake found no MPI).
 *
 * "test_cluster slurm" (ctest api/test_cluster_slurm): the same through srun on a real
 * one-node Slurm cluster on localhost that the test starts in the foreground (munged -F,
 * slurmctld -D, slurmd -D, with a private key, configuration and state in a temporary
 * directory, ports from the test's pid): the result's bytes, cancel and DELETE. A skip (77)
 * that says what stops it when Slurm is not installed or does not come up. */
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

/* small: 5 replicas of a meanfield, with paths (every replica's values in the result) */
static const char spec_small[] =
    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":4000,\"replicas\":5,\"seed\":11,"
    "\"times\":{\"from\":0,\"to\":0.9,\"every\":0.1},\"paths\":true%s}";
/* long: network replicas of a tenth of a second or more each, 1000 of them (minutes) */
static const char spec_long[] = "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":20000,"
                                "\"replicas\":1000,\"seed\":3,\"times\":[0,0.5,1,2]%s}";

static long create_ens(const char *fmt, const char *where, char *id, json_t **state)
{
    char body[512];
    snprintf(body, sizeof body, fmt, where);
    test_resp r = call("POST", "/v1/ensembles", body);
    snprintf(id, 64, "%s", r.status == 202 && r.json ? jstr(r.json, "id") : "");
    if (state) *state = r.status == 202 ? json_incref(r.json) : NULL;
    long st = r.status;
    test_resp_free(&r);
    return st;
}

static json_t *get_state(const char *id)
{
    char path[128];
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    test_resp r = call("GET", path, NULL);
    json_t *j = r.status == 200 ? json_incref(r.json) : NULL;
    test_resp_free(&r);
    return j;
}

/* Poll until it has ended (at most ~120 s: mpirun starts in about a second, slower under
 * the sanitizers); the final state ("gone" if it is not found). */
static const char *wait_end(const char *id)
{
    static char st[32];
    snprintf(st, sizeof st, "gone");
    for (int i = 0; i < 12000; i++) {
        json_t *j = get_state(id);
        if (!j) break;
        snprintf(st, sizeof st, "%s", jstr(j, "state"));
        json_decref(j);
        if (strcmp(st, "queued") && strcmp(st, "running")) break;
        sleep_ms(10);
    }
    return st;
}

/* Poll until at least n replicas are done (at most ~120 s). */
static bool wait_replicas(const char *id, long n)
{
    for (int i = 0; i < 12000; i++) {
        json_t *j = get_state(id);
        long done = j ? jint(j, "replicas_done") : -1;
        bool running = j && strcmp(jstr(j, "state"), "running") == 0;
        json_decref(j);
        if (done >= n) return true;
        if (!running) return false;
        sleep_ms(10);
    }
    return false;
}

static test_resp get_result(const char *id, const char *query)
{
    char path[128];
    snprintf(path, sizeof path, "/v1/ensembles/%s/result%s", id, query);
    return call("GET", path, NULL);
}

/* Processes whose command line holds needle (the ranks of one job hold its spec file's
 * name), and children of pid (zombies included) when pid > 0. */
static int count_procs(const char *needle, pid_t parent)
{
    DIR *d = opendir("/proc");
    int n = 0;
    struct dirent *de;
    while (d && (de = readdir(d))) {
        if (de->d_name[0] < '0' || de->d_name[0] > '9') continue;
        char path[300], buf[4096];
        snprintf(path, sizeof path, "/proc/%s/%s", de->d_name, needle ? "cmdline" : "stat");
        FILE *f = fopen(path, "r");
        if (!f) continue;
        size_t k = fread(buf, 1, sizeof buf - 1, f);
        fclose(f);
        for (size_t i = 0; i < k; i++)
            if (buf[i] == '\0') buf[i] = ' ';
        buf[k] = '\0';
        if (needle) {
            n += strstr(buf, needle) != NULL;
        } else { /* "pid (comm) state ppid ...": the ppid after the last ')' */
            char *p = strrchr(buf, ')');
            int ppid = 0;
            char s;
            if (p && sscanf(p + 1, " %c %d", &s, &ppid) == 2 && ppid == parent) n++;
        }
    }
    if (d) closedir(d);
    return n;
}

/* Wait (at most ~20 s) until no process holds the job's spec file name; true if none. */
static bool ranks_gone(const char *id)
{
    char needle[80];
    snprintf(needle, sizeof needle, "%s.json", id);
    for (int i = 0; i < 200; i++) {
        if (count_procs(needle, 0) == 0) return true;
        sleep_ms(100);
    }
    return false;
}

static bool no_children(pid_t daemon)
{
    for (int i = 0; i < 100; i++) {
        if (count_procs(NULL, daemon) == 0) return true;
        sleep_ms(100);
    }
    return false;
}

/* ---- without a launcher ---- */

static void test_no_launcher(void)
{
    char body[512];
    snprintf(body, sizeof body, spec_small, ",\"where\":\"cluster\"");
    test_resp r = call("POST", "/v1/ensembles", body);
    check_problem(&r, 422, "cluster without a launcher");
    CHECK(strstr(r.body, "no-cluster") != NULL);
    test_resp_free(&r);
    snprintf(body, sizeof body, spec_small, ",\"where\":\"moon\"");
    expect_problem("POST", "/v1/ensembles", body, 422);
    snprintf(body, sizeof body, spec_small, ",\"ranks\":2");
    expect_problem("POST", "/v1/ensembles", body, 422);
    /* "local" is accepted and runs here */
    char id[64];
    json_t *st;
    CHECK(create_ens(spec_small, ",\"where\":\"local\"", id, &st) == 202);
    CHECK(st && strcmp(jstr(st, "where"), "local") == 0 && !json_object_get(st, "ranks"));
    json_decref(st);
    CHECK(strcmp(wait_end(id), "done") == 0);
}

/* ---- with mpirun ---- */

/* The same spec locally and on 2 ranks: the same bytes, JSON and CSV. */
static void test_same_bytes(void)
{
    char loc[64], clu[64];
    json_t *st;
    CHECK(create_ens(spec_small, "", loc, NULL) == 202);
    CHECK(create_ens(spec_small, ",\"where\":\"cluster\",\"ranks\":2", clu, &st) == 202);
    CHECK(st && strcmp(jstr(st, "where"), "cluster") == 0 && jint(st, "ranks") == 2 &&
          strcmp(jstr(st, "state"), "running") == 0);
    json_decref(st);
    CHECK(strcmp(wait_end(loc), "done") == 0);
    CHECKF(strcmp(wait_end(clu), "done") == 0, "cluster ensemble ended %s", wait_end(clu));
    st = get_state(clu);
    CHECK(st && jint(st, "replicas_done") == 5 && jint(st, "points_done") == 5 * 10);
    CHECK(st && jnum(st, "eta_seconds") == 0);
    json_decref(st);
    test_resp a = get_result(loc, ""), b = get_result(clu, "");
    CHECK(a.status == 200 && b.status == 200);
    CHECKF(a.len == b.len && a.len > 0 && memcmp(a.body, b.body, a.len) == 0,
           "cluster result differs from the local one (%zu vs %zu bytes)", b.len, a.len);
    CHECK(strstr(a.body, "\"paths\":[") != NULL);
    test_resp_free(&a);
    test_resp_free(&b);
    a = get_result(loc, "?format=csv");
    b = get_result(clu, "?format=csv");
    CHECK(a.status == 200 && b.status == 200 && strncmp(b.ctype, "text/csv", 8) == 0);
    CHECK(a.len == b.len && a.len > 0 && memcmp(a.body, b.body, a.len) == 0);
    test_resp_free(&a);
    test_resp_free(&b);
    /* one rank too */
    CHECK(create_ens(spec_small, ",\"where\":\"cluster\",\"ranks\":1", clu, NULL) == 202);
    CHECK(strcmp(wait_end(clu), "done") == 0);
    a = get_result(loc, "");
    b = get_result(clu, "");
    CHECK(a.len == b.len && a.len > 0 && memcmp(a.body, b.body, a.len) == 0);
    test_resp_free(&a);
    test_resp_free(&b);
    CHECK(no_children(D.pid));
}

/* Cancel and DELETE while the ranks run: every rank ends, no child is left. */
static void test_cancel_delete(void)
{
    char id[64], path[128];
    CHECK(create_ens(spec_long, ",\"where\":\"cluster\",\"ranks\":2", id, NULL) == 202);
    CHECK(wait_replicas(id, 1));
    /* the per-user limit (1 here) counts the running one */
    char other[64];
    CHECK(create_ens(spec_long, ",\"where\":\"cluster\"", other, NULL) == 429);
    snprintf(path, sizeof path, "/v1/ensembles/%s/cancel", id);
    test_resp r = call("POST", path, NULL);
    CHECK(r.status == 202);
    test_resp_free(&r);
    CHECK(strcmp(wait_end(id), "cancelled") == 0);
    CHECK(ranks_gone(id));
    CHECK(no_children(D.pid));
    json_t *st = get_state(id);
    CHECK(st && jint(st, "replicas_done") < 1000);
    json_decref(st);

    CHECK(create_ens(spec_long, ",\"where\":\"cluster\",\"ranks\":2", id, NULL) == 202);
    CHECK(wait_replicas(id, 1));
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    r = call("DELETE", path, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
    CHECK(ranks_gone(id));
    CHECK(no_children(D.pid));
}

static void test_limits_threshold(void)
{
    char body[512], id[64];
    snprintf(body, sizeof body, spec_small, ",\"where\":\"cluster\",\"ranks\":9");
    expect_problem("POST", "/v1/ensembles", body, 422); /* max-cluster-ranks = 4 */
    snprintf(body, sizeof body, spec_small, ",\"where\":\"cluster\",\"ranks\":0");
    expect_problem("POST", "/v1/ensembles", body, 422);
    snprintf(body, sizeof body, spec_small, ",\"where\":\"cluster\",\"ranks\":\"2\"");
    expect_problem("POST", "/v1/ensembles", body, 422);
    /* cluster-threshold = 100000: 5 x 4000 stays here, 1000 x 20000 goes out (on
     * cluster-ranks = 2), and "local" keeps it here */
    json_t *st;
    CHECK(create_ens(spec_small, "", id, &st) == 202);
    CHECK(st && strcmp(jstr(st, "where"), "local") == 0);
    json_decref(st);
    CHECK(strcmp(wait_end(id), "done") == 0);
    CHECK(create_ens(spec_long, "", id, &st) == 202);
    CHECK(st && strcmp(jstr(st, "where"), "cluster") == 0 && jint(st, "ranks") == 2);
    json_decref(st);
    char path[128];
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    test_resp r = call("DELETE", path, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
    CHECK(ranks_gone(id));
    CHECK(create_ens(spec_long, ",\"where\":\"local\"", id, &st) == 202);
    CHECK(st && strcmp(jstr(st, "where"), "local") == 0);
    json_decref(st);
    snprintf(path, sizeof path, "/v1/ensembles/%s", id);
    r = call("DELETE", path, NULL);
    CHECK(r.status == 204);
    test_resp_free(&r);
}

/* A daemon stopped mid-job ends it; one killed mid-job too (mpirun loses its pipes), and
 * with --data-dir the next start forgets the job's spec file, saying so in its log. */
static void test_daemon_end(const char *const *args)
{
    char dir[] = "/tmp/foam-cluster-data-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    const char *with_dir[40];
    size_t n = 0;
    while (args[n] && n < 36) {
        with_dir[n] = args[n];
        n++;
    }
    with_dir[n] = "--data-dir";
    with_dir[n + 1] = dir;
    with_dir[n + 2] = NULL;
    for (int kill9 = 0; kill9 < 2; kill9++) {
        CHECK(daemon_start(&D, kill9 ? with_dir : args, NULL) == 0);
        char id[64];
        CHECK(create_ens(spec_long, ",\"where\":\"cluster\",\"ranks\":2", id, NULL) == 202);
        CHECK(wait_replicas(id, 1));
        if (kill9) {
            kill(D.pid, SIGKILL);
            daemon_stop(&D); /* reaps it */
        } else {
            CHECK(daemon_stop(&D) == 0);
        }
        CHECKF(ranks_gone(id), "ranks left after the daemon %s", kill9 ? "was killed" : "stopped");
        if (!kill9) continue;
        char spec[160];
        snprintf(spec, sizeof spec, "%s/cluster/%s.json", dir, id);
        CHECK(access(spec, F_OK) == 0); /* left by the killed daemon */
        CHECK(daemon_start(&D, with_dir, NULL) == 0);
        CHECK(access(spec, F_OK) != 0); /* forgotten at the start */
        CHECK(daemon_stop(&D) == 0);
    }
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
}

static void test_failing_launcher(const char *launcher)
{
    const char *args[] = {"--cluster-launcher", launcher, "--cluster-program",
                          "/nonexistent/foam-ensemble", NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    char id[64];
    CHECK(create_ens(spec_small, ",\"where\":\"cluster\"", id, NULL) == 202);
    CHECK(strcmp(wait_end(id), "failed") == 0);
    json_t *st = get_state(id);
    CHECKF(st && strstr(jstr(st, "error"), "launcher exited with status"), "error: %s",
           st ? jstr(st, "error") : "?");
    json_decref(st);
    CHECK(daemon_stop(&D) == 0);
    /* a launcher that is not there */
    const char *bad[] = {"--cluster-launcher", "/nonexistent/mpirun -np {ranks}", NULL};
    CHECK(daemon_start(&D, bad, NULL) == 0);
    CHECK(create_ens(spec_small, ",\"where\":\"cluster\"", id, NULL) == 202);
    CHECK(strcmp(wait_end(id), "failed") == 0);
    st = get_state(id);
    CHECKF(st && strstr(jstr(st, "error"), "cannot start"), "error: %s",
           st ? jstr(st, "error") : "?");
    json_decref(st);
    CHECK(daemon_stop(&D) == 0);
}

/* ---- a one-node Slurm cluster on localhost ---- */

typedef struct slurm {
    char dir[64];
    pid_t munged, ctld, slurmd;
} slurm;

/* Start argv in the background with its output in dir/log; its pid or -1. */
static pid_t start_bg(char *const *argv, const char *log)
{
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
        }
        execvp(argv[0], argv);
        _exit(127);
    }
    return pid;
}

static void stop_bg(pid_t *pid)
{
    if (*pid <= 0) return;
    kill(*pid, SIGTERM);
    for (int i = 0; i < 100 && waitpid(*pid, NULL, WNOHANG) == 0; i++)
        sleep_ms(100);
    if (waitpid(*pid, NULL, WNOHANG) == 0) {
        kill(*pid, SIGKILL);
        waitpid(*pid, NULL, 0);
    }
    *pid = 0;
}

static bool on_path(const char *prog)
{
    const char *path = getenv("PATH");
    char buf[4096];
    snprintf(buf, sizeof buf, "%s:/usr/sbin:/sbin", path ? path : "/usr/bin:/bin");
    for (char *save, *d = strtok_r(buf, ":", &save); d; d = strtok_r(NULL, ":", &save)) {
        char f[4200];
        snprintf(f, sizeof f, "%s/%s", d, prog);
        if (access(f, X_OK) == 0) return true;
    }
    return false;
}

/* The last line of file (for a skip's reason). */
static void last_line(const char *file, char *out, size_t cap)
{
    FILE *f = fopen(file, "r");
    char line[512];
    snprintf(out, cap, "(no output)");
    while (f && fgets(line, sizeof line, f))
        if (line[0] != '\n') {
            line[strcspn(line, "\n")] = '\0';
            snprintf(out, cap, "%s", line);
        }
    if (f) fclose(f);
}

static void slurm_stop(slurm *s)
{
    stop_bg(&s->slurmd);
    stop_bg(&s->ctld);
    stop_bg(&s->munged);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", s->dir);
    if (s->dir[0] && system(cmd) != 0) fprintf(stderr, "could not remove %s\n", s->dir);
}

/* Write the key and configuration, start the three daemons, wait until the node is idle.
 * 0, or 77 with why printed. */
static int slurm_start(slurm *s)
{
    const char *progs[] = {"munged", "slurmctld", "slurmd", "srun", "sinfo"};
    for (size_t i = 0; i < sizeof progs / sizeof *progs; i++)
        if (!on_path(progs[i])) {
            printf("SKIPPED: %s is not installed (scripts/install-test-deps installs munge, "
                   "slurmctld, slurmd and slurm-client)\n",
                   progs[i]);
            return 77;
        }
    snprintf(s->dir, sizeof s->dir, "/tmp/foam-slurm-XXXXXX");
    if (!mkdtemp(s->dir)) return 77;
    chmod(s->dir, 0755); /* munged wants its socket's directory reachable */
    char f[256], key[128];
    snprintf(key, sizeof key, "%s/munge.key", s->dir);
    int fd = open(key, O_WRONLY | O_CREAT | O_TRUNC, 0600), rnd = open("/dev/urandom", O_RDONLY);
    unsigned char k[1024];
    CHECK(fd >= 0 && rnd >= 0 && read(rnd, k, sizeof k) == (ssize_t)sizeof k &&
          write(fd, k, sizeof k) == (ssize_t)sizeof k);
    close(fd);
    close(rnd);
    int port = 20000 + (int)(getpid() % 10000) * 2;
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    snprintf(f, sizeof f, "%s/slurm.conf", s->dir);
    FILE *c = fopen(f, "w");
    CHECK(c != NULL);
    if (!c) return 77;
    fprintf(c,
            "ClusterName=foamtest\nSlurmctldHost=localhost\nSlurmctldPort=%d\nSlurmdPort=%d\n"
            "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=%s/munge.sock\n"
            "SlurmUser=root\nSlurmdUser=root\nStateSaveLocation=%s\nSlurmdSpoolDir=%s\n"
            "SlurmctldPidFile=%s/slurmctld.pid\nSlurmdPidFile=%s/slurmd.pid\n"
            "ProctrackType=proctrack/pgid\nTaskPlugin=task/none\nSelectType=select/cons_tres\n"
            "SelectTypeParameters=CR_Core\nSchedulerType=sched/builtin\nMpiDefault=none\n"
            "ReturnToService=2\nJobAcctGatherType=jobacct_gather/none\n"
            "AccountingStorageType=accounting_storage/none\n"
            "NodeName=localhost NodeHostname=localhost CPUs=%ld State=UNKNOWN\n"
            "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n",
            port, port + 1, s->dir, s->dir, s->dir, s->dir, s->dir, cpus > 0 ? cpus : 1);
    fclose(c);
    setenv("SLURM_CONF", f, 1); /* for sinfo here, and srun under the daemon */
    char sock[128], pidf[128], logf[128], seed[128], log[3][128];
    snprintf(sock, sizeof sock, "--socket=%s/munge.sock", s->dir);
    snprintf(pidf, sizeof pidf, "--pid-file=%s/munged.pid", s->dir);
    snprintf(logf, sizeof logf, "--log-file=%s/munged.log", s->dir);
    snprintf(seed, sizeof seed, "--seed-file=%s/munged.seed", s->dir);
    char keyarg[160];
    snprintf(keyarg, sizeof keyarg, "--key-file=%s", key);
    for (int i = 0; i < 3; i++)
        snprintf(log[i], sizeof log[i], "%s/%s.out", s->dir,
                 (const char *[]){"munged", "slurmctld", "slurmd"}[i]);
    char *m[] = {"munged", "-F", "--force", keyarg, sock, pidf, logf, seed, NULL};
    char *ct[] = {"slurmctld", "-D", "-f", f, NULL};
    char *sd[] = {"slurmd", "-D", "-f", f, "-N", "localhost", NULL};
    s->munged = start_bg(m, log[0]);
    sleep_ms(500);
    s->ctld = start_bg(ct, log[1]);
    s->slurmd = start_bg(sd, log[2]);
    pid_t *pids[] = {&s->munged, &s->ctld, &s->slurmd};
    for (int i = 0; i < 600; i++) { /* up to 60 s */
        for (int k = 0; k < 3; k++)
            if (waitpid(*pids[k], NULL, WNOHANG) == *pids[k]) {
                char why[512];
                last_line(log[k], why, sizeof why);
                *pids[k] = 0;
                printf("SKIPPED: %s could not run here: %s\n",
                       (const char *[]){"munged", "slurmctld", "slurmd"}[k], why);
                slurm_stop(s);
                return 77;
            }
        FILE *p = popen("sinfo -h -o %t 2>/dev/null", "r");
        char st[64] = "";
        if (p) {
            if (!fgets(st, sizeof st, p)) st[0] = '\0';
            pclose(p);
        }
        if (strncmp(st, "idle", 4) == 0) return 0;
        sleep_ms(100);
    }
    char why[512];
    last_line(log[2], why, sizeof why);
    printf("SKIPPED: the Slurm node did not become idle within 60 s (slurmd: %s)\n", why);
    slurm_stop(s);
    return 77;
}

/* srun as the launcher: the same bytes, cancel and DELETE end every rank. */
static int test_slurm(void)
{
#if !defined(FOAM_ENSEMBLE_PATH)
    printf("SKIPPED: foam-ensemble is not built (CMake found no MPI)\n");
    return 77;
#else
    slurm s = {0};
    int rc = slurm_start(&s);
    if (rc) return rc;
    /* --mpi=pmix: Open MPI's ranks find each other through Slurm's PMIx; --overcommit: two
     * ranks even on a one-CPU node */
    const char *args[] = {"--cluster-launcher",
                          "env ASAN_OPTIONS=detect_leaks=0 srun --mpi=pmix --overcommit -n {ranks}",
                          "--cluster-program",
                          FOAM_ENSEMBLE_PATH,
                          "--max-cluster-ensembles-per-user",
                          "1",
                          NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    test_same_bytes();
    test_cancel_delete();
    CHECK(daemon_stop(&D) == 0);
    FILE *p = popen("squeue -h 2>/dev/null | wc -l", "r");
    int jobs = -1;
    if (p) {
        if (fscanf(p, "%d", &jobs) != 1) jobs = -1;
        pclose(p);
    }
    CHECKF(jobs == 0, "%d Slurm jobs left", jobs);
    slurm_stop(&s);
    return TEST_DONE();
#endif
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "slurm") == 0) return test_slurm();
    CHECK(daemon_start(&D, NULL, NULL) == 0);
    test_no_launcher();
    CHECK(daemon_stop(&D) == 0);
#if !defined(FOAM_ENSEMBLE_PATH) || !defined(MPIEXEC_PATH)
    printf("SKIPPED: foam-ensemble is not built (CMake found no MPI): no cluster launcher\n");
    return TEST_DONE() ? 1 : 77;
#else
    /* Open MPI never frees its own start-up allocations: no leak check of the ranks (the
     * daemon's own are still checked: it is not started through env) */
    char launcher[1024];
    snprintf(launcher, sizeof launcher,
             "env ASAN_OPTIONS=detect_leaks=0 %s --allow-run-as-root --oversubscribe -np {ranks}",
             MPIEXEC_PATH);
    const char *args[] = {"--cluster-launcher",
                          launcher,
                          "--cluster-program",
                          FOAM_ENSEMBLE_PATH,
                          "--max-cluster-ranks",
                          "4",
                          "--max-cluster-ensembles-per-user",
                          "1",
                          "--cluster-threshold",
                          "100000",
                          "--cluster-grace-ms",
                          "10000",
                          NULL};
    CHECK(daemon_start(&D, args, NULL) == 0);
    test_same_bytes();
    test_cancel_delete();
    test_limits_threshold();
    CHECK(daemon_stop(&D) == 0);
    test_daemon_end(args);
    test_failing_launcher(launcher);
    return TEST_DONE();
#endif
}
