/* config.h -- the daemon's named settings (limits, network, behaviour) and their flags. */
#ifndef FOAMD_CONFIG_H
#define FOAMD_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "model.h"

#define CFG_MAX_CLASSES 16 /* model classes a configuration has cell limits for */
#define CFG_MAX_KEYS 96    /* settings in all, cell limits included */
/* where a setting's value came from (srv_config.origin): a positive value is the line of the
 * --config file */
#define CFG_FROM_DEFAULT 0
#define CFG_FROM_ARGV (-1)

typedef struct srv_config {
    char config[4096];                      /* --config file ("" none) */
    bool print_config, help_man, help_conf; /* print and exit */
    int command; /* argv index of a command word (foamd ... token ...), 0 if none */
    char bind[64];
    uint64_t port;
    uint64_t threads;           /* HTTP worker threads */
    uint64_t max_body_bytes;    /* request body limit (413 above) */
    uint64_t max_sessions;      /* sessions in total (503 above) */
    uint64_t max_sessions_user; /* sessions per user (429 above) */
    /* --max-cells-NAME of each class, in model_classes() order (from max_cells_default) */
    uint64_t max_cells[CFG_MAX_CLASSES];
    uint64_t memory_budget;  /* bytes, sum of session estimates (503 above) */
    uint64_t chunk_ruptures; /* ruptures between snapshots / cancel checks */
    uint64_t step_nice;      /* nice value of step threads */
    uint64_t max_operations; /* concurrently running background steps (503 above) */
    uint64_t max_connections;
    uint64_t connection_timeout;          /* seconds */
    uint64_t header_deadline;             /* seconds from accept to a complete request head */
    uint64_t request_deadline;            /* seconds from a request's head to its whole body */
    uint64_t max_connections_per_address; /* open connections from one client address */
    uint64_t max_renders;                 /* snapshot pictures being built or sent at once */
    uint64_t max_snapshots;               /* states one snapshots.svg draws */
    uint64_t max_event_streams;           /* event streams open at once (503 above) */
    uint64_t max_event_streams_user;      /* ... of one named user (429 above) */
    uint64_t max_event_streams_address;   /* ... from one address (ev_address_limit) */
    uint64_t event_ring;                  /* recent events a session keeps for resumes */
    uint64_t event_heartbeat_ms;          /* comment on idle streams this often */
    char allow_host[1024];                /* Host names accepted besides loopback ones */
    uint64_t shutdown_grace_ms;  /* at shutdown, how long answers to waiting steps may take */
    char tokens[4096];           /* path of the token file, "" = no authentication */
    char tls_cert[4096];         /* PEM certificate file, "" = plain HTTP */
    char tls_key[4096];          /* its PEM private key file */
    char cors_origin[256];       /* "" = no CORS headers */
    char data_dir[4096];         /* "" = in memory only; else the store (store.c) */
    char check_data[4096];       /* verify this store and exit */
    uint64_t checkpoint_seconds; /* checkpoint once a session's replay would take longer */
    uint64_t restore_seconds;    /* ... or once the replay of all sessions would take longer */
    uint64_t restore_threads;    /* threads of a restore (0: the online CPUs) */
    uint64_t data_max_bytes;     /* largest store (0: the disk's room) */
    uint64_t data_reserve_bytes; /* space held back for deletes on a full disk (0: none) */
    bool insecure_bind;
    bool quiet;
    char log_format[8];     /* "text" or "json" (the request log) */
    char trusted_proxy[64]; /* address whose X-Forwarded-For is believed, "" none */
    /* ensembles (ensemble_run.h) */
    uint64_t ensemble_threads;      /* replica threads of the (one) running ensemble */
    uint64_t max_ensemble_replicas; /* replicas of one ensemble (413 above) */
    uint64_t max_ensemble_times;    /* recording times of one ensemble or series (413) */
    uint64_t max_ensemble_points;   /* replicas x times of one ensemble (413 above) */
    /* cluster ensembles (cluster.h) */
    char cluster_launcher[1024];         /* the launcher command, "" = no cluster */
    char cluster_program[4096];          /* foam-ensemble's path ("" = beside foamd) */
    uint64_t cluster_ranks;              /* ranks when a request names none */
    uint64_t max_cluster_ranks;          /* ranks one request may ask for */
    uint64_t cluster_threshold;          /* replicas x cells that send it there (0: off) */
    uint64_t max_cluster_ensembles;      /* launched at once in total (503) */
    uint64_t max_cluster_ensembles_user; /* ... per user (429) */
    uint64_t cluster_grace_ms;           /* SIGTERM to SIGKILL */
    int origin[CFG_MAX_KEYS];            /* each setting's CFG_FROM_ or line (config.c's keys) */
} srv_config;

/* Defaults for every setting. This function can't fail. */
void cfg_defaults(srv_config *c);
/* Parse argv into c: the --config file first, then the flags over it. Returns 0 on success,
 * 1 if --help or --print-config was printed (exit 0), -1 on a usage error or a bad file
 * (message written to err, errlen bytes; a file's errors name it and the line). */
int cfg_parse(srv_config *c, int argc, char **argv, char *err, size_t errlen);
/* Print the settings in force as a configuration file, each with its origin in a comment. */
void cfg_print(const srv_config *c, FILE *out);
/* Print the manual page foamd(1) in roff, and every setting as a commented file. */
void cfg_man(FILE *out);
void cfg_conf(FILE *out);
/* Print the usage text with every setting, its default and meaning. */
void cfg_usage(const char *prog);
/* The configured cell limit (--max-cells-NAME) of a class (0 if it is not registered). */
uint64_t cfg_max_cells(const srv_config *c, const model_class *cls);

#endif
