#define _POSIX_C_SOURCE 200809L
#include "csv_prefetch.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BLOCK_ROWS 1024
#define N_BLOCKS 4

typedef struct {
    csv_row rows[BLOCK_ROWS];
    int n;
    int status; /* 0: more blocks follow, 1: end of file after these rows, −1: error after them */
    char err[1024];
} block;

struct csv_prefetch {
    csv_reader *rd;
    int track_col;
    block blocks[N_BLOCKS];
    int full[N_BLOCKS];
    int stop;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    pthread_t thread;
    int cur;   /* consumer's block */
    int have;  /* consumer holds block cur */
    int pos;   /* next row in it */
};

static void *reader(void *arg)
{
    csv_prefetch *pf = (csv_prefetch *)arg;
    int b = 0;
    for (;;) {
        block *bl = &pf->blocks[b];
        int i;
        pthread_mutex_lock(&pf->mu);
        while (pf->full[b] && !pf->stop) {
            pthread_cond_wait(&pf->cv, &pf->mu);
        }
        if (pf->stop) {
            pthread_mutex_unlock(&pf->mu);
            return NULL;
        }
        pthread_mutex_unlock(&pf->mu);
        bl->n = 0;
        bl->status = 0;
        for (i = 0; i < BLOCK_ROWS; ++i) {
            csv_row *r = &bl->rows[i];
            const int st = csv_next(pf->rd, r->v, r->empty, bl->err, sizeof bl->err);
            if (st != 1) {
                bl->status = st == 0 ? 1 : -1;
                break;
            }
            r->line = pf->rd->line;
            r->track_pos = pf->track_col >= 0 ? pf->rd->field_pos[pf->track_col] : 0;
            r->offset = pf->rd->offset_bytes;
            r->time_sec = pf->rd->time_sec;
            r->time_frac = pf->rd->time_frac;
            bl->n += 1;
        }
        pthread_mutex_lock(&pf->mu);
        pf->full[b] = 1;
        pthread_cond_broadcast(&pf->cv);
        pthread_mutex_unlock(&pf->mu);
        if (bl->status != 0) {
            return NULL;
        }
        b = (b + 1) % N_BLOCKS;
    }
}

csv_prefetch *csv_prefetch_start(csv_reader *rd, int track_col)
{
    csv_prefetch *pf = calloc(1, sizeof *pf);
    if (!pf) {
        return NULL;
    }
    pf->rd = rd;
    pf->track_col = track_col;
    pthread_mutex_init(&pf->mu, NULL);
    pthread_cond_init(&pf->cv, NULL);
    if (pthread_create(&pf->thread, NULL, reader, pf) != 0) {
        pthread_mutex_destroy(&pf->mu);
        pthread_cond_destroy(&pf->cv);
        free(pf);
        return NULL;
    }
    return pf;
}

int csv_prefetch_next(csv_prefetch *pf, const csv_row **row, char *err, size_t errlen)
{
    for (;;) {
        if (pf->have) {
            block *bl = &pf->blocks[pf->cur];
            if (pf->pos < bl->n) {
                *row = &bl->rows[pf->pos++];
                return 1;
            }
            if (bl->status != 0) {
                if (bl->status < 0) {
                    snprintf(err, errlen, "%s", bl->err);
                    return -1;
                }
                return 0;
            }
            pthread_mutex_lock(&pf->mu);
            pf->full[pf->cur] = 0;
            pthread_cond_broadcast(&pf->cv);
            pthread_mutex_unlock(&pf->mu);
            pf->cur = (pf->cur + 1) % N_BLOCKS;
            pf->have = 0;
        }
        pthread_mutex_lock(&pf->mu);
        while (!pf->full[pf->cur]) {
            pthread_cond_wait(&pf->cv, &pf->mu);
        }
        pthread_mutex_unlock(&pf->mu);
        pf->have = 1;
        pf->pos = 0;
    }
}

void csv_prefetch_stop(csv_prefetch *pf)
{
    if (!pf) {
        return;
    }
    pthread_mutex_lock(&pf->mu);
    pf->stop = 1;
    pthread_cond_broadcast(&pf->cv);
    pthread_mutex_unlock(&pf->mu);
    pthread_join(pf->thread, NULL);
    pthread_mutex_destroy(&pf->mu);
    pthread_cond_destroy(&pf->cv);
    free(pf);
}
