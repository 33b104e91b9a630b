/* par.c: the parallel loop of par.h. */
#include <pthread.h>

#include "base/par.h"

typedef struct pool {
    void (*fn)(void *ctx, int i);
    void *ctx;
    int n, next;
    pthread_mutex_t lock;
} pool;

static void *worker(void *arg)
{
    pool *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        int i = p->next++;
        pthread_mutex_unlock(&p->lock);
        if (i >= p->n)
            return NULL;
        p->fn(p->ctx, i);
    }
}

void fm_par_for(int threads, int n, void (*fn)(void *ctx, int i), void *ctx)
{
    pool p = {fn, ctx, n, 0, PTHREAD_MUTEX_INITIALIZER};
    int nt = threads < n ? threads : n;
    pthread_t th[64];
    int started = 0;
    for (; started < nt - 1 && started < 64; started++)
        if (pthread_create(&th[started], NULL, worker, &p))
            break;
    worker(&p);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    pthread_mutex_destroy(&p.lock);
}
