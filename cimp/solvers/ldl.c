/* cimp's sparse LDL^T factorization behind HSL MA27's calling convention (ma27id, ma27ad,
 * ma27bd, ma27cd), so that IPOPT loads it through its `hsllib` option with
 * `linear_solver ma27` (see cimp/solvers/ldl.py). No HSL code: only the interface.
 *
 * Ordering: minimum degree on the graph of the matrix, where a node whose diagonal is zero
 * (a constraint row of a KKT matrix with no regularization) is eligible only once one of
 * its neighbours has been eliminated, which puts a nonzero on its diagonal. This keeps a
 * factorization without pivoting away from structurally zero pivots. The ordering needs
 * the diagonal's values, so it is computed at the first factorization and then kept. IPOPT
 * analyses afresh at every solve, so the orderings of the newest ORDERINGS (pattern, zero
 * diagonal) pairs are kept too: a replan of the same NLP reuses its ordering, which is the
 * same one it would compute.
 *
 * Factorization: up-looking LDL^T without pivoting. A pivot not larger than `tol` times the
 * largest entry of its row of the matrix is counted as a zero pivot and the matrix reported
 * singular (IFLAG = 3), upon which IPOPT regularizes it. The inertia reported to IPOPT
 * (INFO(15), the negative eigenvalues) is the sign count of D (Sylvester's law).
 *
 * State: each analysis (ma27ad) creates a handle whose id is written into IKEEP; the
 * factorization copies it into IW, where the solve finds it. The newest KEEP handles are
 * kept (IPOPT re-analyses at every solve and a solve uses one or two at a time, so only
 * more than KEEP solves alive at once in one process, threads, would lose theirs).
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define KEEP 32

typedef struct {
  int used;
  long long id;
  int n, nz;
  int *irn, *icn; /* 0-based entries, either triangle, duplicates allowed */
  int ordered;
  int *perm, *iperm;     /* perm[k]: original index of pivot k */
  int *Ap, *Ai, *dst;    /* permuted upper-triangular CSC; entry -> Ax position */
  double *Ax, *rowmax;
  int *parent, *Lnz, *Lp, *Li, *flag, *pattern;
  double *Lx, *D, *Y;
} Handle;

static Handle slots[KEEP];
static long long next_id = 1;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

static void release(Handle *h) {
  void *ptrs[] = {h->irn, h->icn, h->perm, h->iperm, h->Ap, h->Ai, h->dst, h->Ax,
                  h->rowmax, h->parent, h->Lnz, h->Lp, h->Li, h->flag, h->pattern,
                  h->Lx, h->D, h->Y};
  for (size_t i = 0; i < sizeof(ptrs) / sizeof(ptrs[0]); ++i) free(ptrs[i]);
  memset(h, 0, sizeof(*h));
}

static void put_id(int *where, long long id) {
  where[0] = (int)(id & 0x7fffffff);
  where[1] = (int)(id >> 31);
}

static long long get_id(const int *where) {
  return (long long)where[0] | ((long long)where[1] << 31);
}

static Handle *find(long long id) {
  Handle *h = NULL;
  pthread_mutex_lock(&lock);
  for (int i = 0; i < KEEP; ++i)
    if (slots[i].used && slots[i].id == id) h = &slots[i];
  pthread_mutex_unlock(&lock);
  return h;
}

static int cmp_int(const void *a, const void *b) {
  int x = *(const int *)a, y = *(const int *)b;
  return (x > y) - (x < y);
}

/* sort and remove duplicates in place; return the new length */
static int sort_unique(int *a, int len) {
  if (len <= 1) return len;
  qsort(a, (size_t)len, sizeof(int), cmp_int);
  int m = 1;
  for (int i = 1; i < len; ++i)
    if (a[i] != a[m - 1]) a[m++] = a[i];
  return m;
}

/* ---- minimum degree ordering with degree buckets ---------------------------------- */
typedef struct {
  int n;
  int **adj, *len, *cap;
  int *head, *next, *prev, *deg, *inq;
  int mindeg;
} MD;

static void md_push(MD *m, int u) {
  int d = m->len[u];
  m->deg[u] = d;
  m->prev[u] = -1;
  m->next[u] = m->head[d];
  if (m->head[d] >= 0) m->prev[m->head[d]] = u;
  m->head[d] = u;
  m->inq[u] = 1;
  if (d < m->mindeg) m->mindeg = d;
}

static void md_remove(MD *m, int u) {
  if (!m->inq[u]) return;
  int d = m->deg[u];
  if (m->prev[u] >= 0)
    m->next[m->prev[u]] = m->next[u];
  else
    m->head[d] = m->next[u];
  if (m->next[u] >= 0) m->prev[m->next[u]] = m->prev[u];
  m->inq[u] = 0;
}

static int order(Handle *h, const double *A) {
  const int n = h->n;
  MD m;
  memset(&m, 0, sizeof(m));
  m.n = n;
  m.adj = calloc((size_t)n, sizeof(int *));
  m.len = calloc((size_t)n, sizeof(int));
  m.cap = calloc((size_t)n, sizeof(int));
  m.head = malloc((size_t)(n + 1) * sizeof(int));
  m.next = malloc((size_t)n * sizeof(int));
  m.prev = malloc((size_t)n * sizeof(int));
  m.deg = calloc((size_t)n, sizeof(int));
  m.inq = calloc((size_t)n, sizeof(int));
  char *nonzero_diag = calloc((size_t)n, 1), *done = calloc((size_t)n, 1);
  int *count = calloc((size_t)n, sizeof(int));
  int *merged = malloc((size_t)(n + 1) * sizeof(int)), *nb = malloc((size_t)(n + 1) * sizeof(int));
  if (!m.adj || !m.len || !m.cap || !m.head || !m.next || !m.prev || !m.deg || !m.inq ||
      !nonzero_diag || !done || !count || !merged || !nb)
    return -1;
  for (int e = 0; e < h->nz; ++e) {
    int i = h->irn[e], j = h->icn[e];
    if (i < 0 || j < 0 || i >= n || j >= n) continue;
    if (i == j) {
      if (A[e] != 0.0) nonzero_diag[i] = 1;
      continue;
    }
    count[i]++;
    count[j]++;
  }
  for (int i = 0; i < n; ++i) {
    m.cap[i] = count[i] > 4 ? count[i] : 4;
    m.adj[i] = malloc((size_t)m.cap[i] * sizeof(int));
    if (!m.adj[i]) return -1;
  }
  for (int e = 0; e < h->nz; ++e) {
    int i = h->irn[e], j = h->icn[e];
    if (i < 0 || j < 0 || i >= n || j >= n || i == j) continue;
    m.adj[i][m.len[i]++] = j;
    m.adj[j][m.len[j]++] = i;
  }
  for (int i = 0; i < n; ++i) m.len[i] = sort_unique(m.adj[i], m.len[i]);
  for (int d = 0; d <= n; ++d) m.head[d] = -1;
  m.mindeg = n;
  for (int i = 0; i < n; ++i)
    if (nonzero_diag[i] || m.len[i] == 0) md_push(&m, i);
  for (int k = 0; k < n; ++k) {
    int p = -1;
    while (m.mindeg <= n - 1 && m.head[m.mindeg] < 0) m.mindeg++;
    if (m.mindeg <= n - 1 && m.head[m.mindeg] >= 0) {
      p = m.head[m.mindeg];
      md_remove(&m, p);
    } else { /* only ineligible nodes left: the one of smallest degree */
      for (int i = 0; i < n; ++i)
        if (!done[i] && (p < 0 || m.len[i] < m.len[p])) p = i;
    }
    done[p] = 1;
    h->perm[k] = p;
    int nl = m.len[p];
    memcpy(nb, m.adj[p], (size_t)nl * sizeof(int));
    for (int a = 0; a < nl; ++a) {
      int u = nb[a];
      md_remove(&m, u);
      /* adj[u] := (adj[u] U nb) \ {u, p}; both sorted */
      int x = 0, y = 0, t = 0;
      const int *au = m.adj[u];
      int lu = m.len[u];
      while (x < lu || y < nl) {
        int v;
        if (y >= nl || (x < lu && au[x] < nb[y]))
          v = au[x++];
        else if (x >= lu || nb[y] < au[x])
          v = nb[y++];
        else {
          v = au[x++];
          y++;
        }
        if (v != u && v != p) merged[t++] = v;
      }
      if (t > m.cap[u]) {
        free(m.adj[u]);
        m.cap[u] = 2 * t;
        m.adj[u] = malloc((size_t)m.cap[u] * sizeof(int));
        if (!m.adj[u]) return -1;
      }
      memcpy(m.adj[u], merged, (size_t)t * sizeof(int));
      m.len[u] = t;
      md_push(&m, u); /* its diagonal now holds fill: eligible */
    }
    free(m.adj[p]);
    m.adj[p] = NULL;
    m.len[p] = 0;
  }
  for (int k = 0; k < n; ++k) h->iperm[h->perm[k]] = k;
  for (int i = 0; i < n; ++i) free(m.adj[i]);
  free(m.adj); free(m.len); free(m.cap); free(m.head); free(m.next); free(m.prev);
  free(m.deg); free(m.inq); free(nonzero_diag); free(done); free(count); free(merged);
  free(nb);
  return 0;
}

/* orderings of recent analyses, by (pattern, nonzero diagonal): see the header */
#define ORDERINGS 8

typedef struct {
  long long stamp;
  int n, nz;
  int *irn, *icn, *perm;
  char *diag;
} Ordering;

static Ordering orderings[ORDERINGS];
static long long ordering_clock = 0, orderings_computed = 0, orderings_reused = 0;

static void forget_ordering(Ordering *o) {
  free(o->irn); free(o->icn); free(o->perm); free(o->diag);
  memset(o, 0, sizeof(*o));
}

static int same_ordering(const Ordering *o, const Handle *h, const char *diag) {
  return o->perm && o->n == h->n && o->nz == h->nz &&
         !memcmp(o->irn, h->irn, (size_t)h->nz * sizeof(int)) &&
         !memcmp(o->icn, h->icn, (size_t)h->nz * sizeof(int)) &&
         !memcmp(o->diag, diag, (size_t)h->n);
}

static int cached_order(Handle *h, const double *A) {
  const int n = h->n;
  char *diag = calloc((size_t)n, 1);
  if (!diag) return -1;
  for (int e = 0; e < h->nz; ++e) {
    int i = h->irn[e], j = h->icn[e];
    if (i == j && i >= 0 && i < n && A[e] != 0.0) diag[i] = 1;
  }
  int hit = 0;
  pthread_mutex_lock(&lock);
  for (int s = 0; s < ORDERINGS && !hit; ++s)
    if (same_ordering(&orderings[s], h, diag)) {
      memcpy(h->perm, orderings[s].perm, (size_t)n * sizeof(int));
      orderings[s].stamp = ++ordering_clock;
      orderings_reused++;
      hit = 1;
    }
  pthread_mutex_unlock(&lock);
  if (hit) {
    free(diag);
    for (int k = 0; k < n; ++k) h->iperm[h->perm[k]] = k;
    return 0;
  }
  if (order(h, A)) {
    free(diag);
    return -1;
  }
  Ordering o = {0};
  o.n = n;
  o.nz = h->nz;
  o.diag = diag;
  o.irn = malloc((size_t)(h->nz > 0 ? h->nz : 1) * sizeof(int));
  o.icn = malloc((size_t)(h->nz > 0 ? h->nz : 1) * sizeof(int));
  o.perm = malloc((size_t)n * sizeof(int));
  if (!o.irn || !o.icn || !o.perm) { /* not kept: the next analysis orders again */
    forget_ordering(&o);
    return 0;
  }
  memcpy(o.irn, h->irn, (size_t)h->nz * sizeof(int));
  memcpy(o.icn, h->icn, (size_t)h->nz * sizeof(int));
  memcpy(o.perm, h->perm, (size_t)n * sizeof(int));
  pthread_mutex_lock(&lock);
  orderings_computed++;
  int slot = 0;
  for (int s = 0; s < ORDERINGS; ++s) { /* a free slot, else the least recently used */
    if (!orderings[s].perm) { slot = s; break; }
    if (orderings[s].stamp < orderings[slot].stamp) slot = s;
  }
  forget_ordering(&orderings[slot]);
  o.stamp = ++ordering_clock;
  orderings[slot] = o;
  pthread_mutex_unlock(&lock);
  return 0;
}

/* how many orderings were computed and how many reused, since the library was loaded */
void cimp_ldl_orderings(long long *computed, long long *reused) {
  pthread_mutex_lock(&lock);
  *computed = orderings_computed;
  *reused = orderings_reused;
  pthread_mutex_unlock(&lock);
}

/* the permuted upper-triangular pattern, the entry map and the symbolic factorization */
static int analyse(Handle *h, const double *A) {
  const int n = h->n;
  h->perm = malloc((size_t)n * sizeof(int));
  h->iperm = malloc((size_t)n * sizeof(int));
  if (!h->perm || !h->iperm || cached_order(h, A)) return -1;
  int *cnt = calloc((size_t)n + 1, sizeof(int));
  if (!cnt) return -1;
  for (int e = 0; e < h->nz; ++e) {
    int i = h->irn[e], j = h->icn[e];
    if (i < 0 || j < 0 || i >= n || j >= n) continue;
    int a = h->iperm[i], b = h->iperm[j];
    cnt[a > b ? a : b]++;
  }
  int *start = malloc((size_t)(n + 1) * sizeof(int));
  if (!start) return -1;
  int total = 0;
  for (int k = 0; k < n; ++k) {
    start[k] = total;
    total += cnt[k] + 1; /* + the diagonal */
  }
  start[n] = total;
  int *rows = malloc((size_t)(total > 0 ? total : 1) * sizeof(int));
  int *fill = calloc((size_t)n, sizeof(int));
  if (!rows || !fill) return -1;
  for (int k = 0; k < n; ++k) rows[start[k] + fill[k]++] = k;
  for (int e = 0; e < h->nz; ++e) {
    int i = h->irn[e], j = h->icn[e];
    if (i < 0 || j < 0 || i >= n || j >= n) continue;
    int a = h->iperm[i], b = h->iperm[j];
    if (a > b) { int t = a; a = b; b = t; }
    rows[start[b] + fill[b]++] = a;
  }
  h->Ap = malloc((size_t)(n + 1) * sizeof(int));
  h->Ai = malloc((size_t)(total > 0 ? total : 1) * sizeof(int));
  if (!h->Ap || !h->Ai) return -1;
  h->Ap[0] = 0;
  for (int k = 0; k < n; ++k) {
    int len = sort_unique(rows + start[k], fill[k]);
    memcpy(h->Ai + h->Ap[k], rows + start[k], (size_t)len * sizeof(int));
    h->Ap[k + 1] = h->Ap[k] + len;
  }
  free(cnt); free(start); free(rows); free(fill);
  h->dst = malloc((size_t)(h->nz > 0 ? h->nz : 1) * sizeof(int));
  if (!h->dst) return -1;
  for (int e = 0; e < h->nz; ++e) {
    int i = h->irn[e], j = h->icn[e];
    h->dst[e] = -1;
    if (i < 0 || j < 0 || i >= n || j >= n) continue;
    int a = h->iperm[i], b = h->iperm[j];
    if (a > b) { int t = a; a = b; b = t; }
    int lo = h->Ap[b], hi = h->Ap[b + 1] - 1;
    while (lo < hi) {
      int mid = (lo + hi) / 2;
      if (h->Ai[mid] < a) lo = mid + 1; else hi = mid;
    }
    h->dst[e] = lo;
  }
  int nnz = h->Ap[n];
  h->Ax = malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof(double));
  h->rowmax = malloc((size_t)n * sizeof(double));
  h->parent = malloc((size_t)n * sizeof(int));
  h->Lnz = calloc((size_t)n, sizeof(int));
  h->flag = malloc((size_t)n * sizeof(int));
  h->pattern = malloc((size_t)n * sizeof(int));
  h->Lp = malloc((size_t)(n + 1) * sizeof(int));
  h->D = malloc((size_t)n * sizeof(double));
  h->Y = calloc((size_t)n, sizeof(double));
  if (!h->Ax || !h->rowmax || !h->parent || !h->Lnz || !h->flag || !h->pattern || !h->Lp ||
      !h->D || !h->Y)
    return -1;
  /* elimination tree and the column counts of L */
  for (int k = 0; k < n; ++k) {
    h->parent[k] = -1;
    h->flag[k] = k;
    for (int p = h->Ap[k]; p < h->Ap[k + 1]; ++p)
      for (int i = h->Ai[p]; i < k && h->flag[i] != k; i = h->parent[i]) {
        if (h->parent[i] == -1) h->parent[i] = k;
        h->Lnz[i]++;
        h->flag[i] = k;
      }
  }
  h->Lp[0] = 0;
  for (int k = 0; k < n; ++k) h->Lp[k + 1] = h->Lp[k] + h->Lnz[k];
  int lnz = h->Lp[n];
  h->Li = malloc((size_t)(lnz > 0 ? lnz : 1) * sizeof(int));
  h->Lx = malloc((size_t)(lnz > 0 ? lnz : 1) * sizeof(double));
  if (!h->Li || !h->Lx) return -1;
  h->ordered = 1;
  return 0;
}

/* numeric LDL^T: the number of negative pivots, or -1 - (the number of zero pivots) */
static int factor(Handle *h, const double *A, double tol) {
  const int n = h->n, nnz = h->Ap[n];
  for (int p = 0; p < nnz; ++p) h->Ax[p] = 0.0;
  for (int e = 0; e < h->nz; ++e)
    if (h->dst[e] >= 0) h->Ax[h->dst[e]] += A[e];
  for (int k = 0; k < n; ++k) h->rowmax[k] = 0.0;
  for (int k = 0; k < n; ++k)
    for (int p = h->Ap[k]; p < h->Ap[k + 1]; ++p) {
      double v = fabs(h->Ax[p]);
      int i = h->Ai[p];
      if (v > h->rowmax[k]) h->rowmax[k] = v;
      if (v > h->rowmax[i]) h->rowmax[i] = v;
    }
  int neg = 0, zero = 0;
  for (int k = 0; k < n; ++k) {
    int top = n;
    h->flag[k] = k;
    h->Lnz[k] = 0;
    for (int p = h->Ap[k]; p < h->Ap[k + 1]; ++p) {
      int i = h->Ai[p], len = 0;
      h->Y[i] += h->Ax[p];
      for (; h->flag[i] != k; i = h->parent[i]) {
        h->pattern[len++] = i;
        h->flag[i] = k;
      }
      while (len > 0) h->pattern[--top] = h->pattern[--len];
    }
    double d = h->Y[k];
    h->Y[k] = 0.0;
    for (; top < n; ++top) {
      int i = h->pattern[top];
      double yi = h->Y[i];
      h->Y[i] = 0.0;
      int end = h->Lp[i] + h->Lnz[i];
      for (int p = h->Lp[i]; p < end; ++p) h->Y[h->Li[p]] -= h->Lx[p] * yi;
      double l = yi / h->D[i];
      d -= l * yi;
      h->Li[end] = k;
      h->Lx[end] = l;
      h->Lnz[i]++;
    }
    double floor = tol * (h->rowmax[k] > 0.0 ? h->rowmax[k] : 1.0);
    if (!(fabs(d) > floor) || !isfinite(d)) {
      zero++;
      d = d < 0.0 ? -floor : floor;
      if (!(d != 0.0)) d = 1e-300;
    }
    if (d < 0.0) neg++;
    h->D[k] = d;
  }
  return zero ? -1 - zero : neg;
}

static void solve(Handle *h, double *b) {
  const int n = h->n;
  double *x = h->Y;
  for (int k = 0; k < n; ++k) x[k] = b[h->perm[k]];
  for (int j = 0; j < n; ++j) {
    double xj = x[j];
    for (int p = h->Lp[j]; p < h->Lp[j] + h->Lnz[j]; ++p) x[h->Li[p]] -= h->Lx[p] * xj;
  }
  for (int j = 0; j < n; ++j) x[j] /= h->D[j];
  for (int j = n - 1; j >= 0; --j) {
    double s = x[j];
    for (int p = h->Lp[j]; p < h->Lp[j] + h->Lnz[j]; ++p) s -= h->Lx[p] * x[h->Li[p]];
    x[j] = s;
  }
  for (int k = 0; k < n; ++k) {
    b[h->perm[k]] = x[k];
    x[k] = 0.0;
  }
}

/* ---- the MA27 entry points ---------------------------------------------------------- */
void ma27id_(int *icntl, double *cntl) {
  for (int i = 0; i < 30; ++i) icntl[i] = 0;
  for (int i = 0; i < 5; ++i) cntl[i] = 0.0;
  cntl[0] = 1e-8;
}

void ma27ad_(int *N, int *NZ, const int *IRN, const int *ICN, int *IW, int *LIW, int *IKEEP,
             int *IW1, int *NSTEPS, int *IFLAG, int *ICNTL, double *CNTL, int *INFO,
             double *OPS) {
  (void)IW; (void)LIW; (void)IW1; (void)ICNTL; (void)CNTL;
  for (int i = 0; i < 20; ++i) INFO[i] = 0;
  *NSTEPS = 1;
  *OPS = 0.0;
  *IFLAG = 0;
  if (*N < 1 || *NZ < 0) {
    INFO[0] = *IFLAG = -1;
    return;
  }
  pthread_mutex_lock(&lock);
  int slot = 0;
  for (int i = 0; i < KEEP; ++i) { /* a free slot, else the oldest analysis */
    if (!slots[i].used) { slot = i; break; }
    if (slots[i].id < slots[slot].id) slot = i;
  }
  Handle *h = &slots[slot];
  if (h->used) release(h);
  h->used = 1;
  h->id = next_id++;
  pthread_mutex_unlock(&lock);
  h->n = *N;
  h->nz = *NZ;
  h->irn = malloc((size_t)(h->nz > 0 ? h->nz : 1) * sizeof(int));
  h->icn = malloc((size_t)(h->nz > 0 ? h->nz : 1) * sizeof(int));
  if (!h->irn || !h->icn) {
    INFO[0] = *IFLAG = -5;
    return;
  }
  for (int e = 0; e < h->nz; ++e) {
    h->irn[e] = IRN[e] - 1;
    h->icn[e] = ICN[e] - 1;
  }
  put_id(IKEEP, h->id);
  INFO[4] = *NZ + 1;            /* NRLNEC: the values only; the factor is kept here */
  INFO[5] = 2 * *NZ + 3 * *N + 1; /* NIRNEC */
}

void ma27bd_(int *N, int *NZ, const int *IRN, const int *ICN, double *A, int *LA, int *IW,
             int *LIW, int *IKEEP, int *NSTEPS, int *MAXFRT, int *IW1, int *ICNTL, double *CNTL,
             int *INFO) {
  (void)NZ; (void)IRN; (void)ICN; (void)LA; (void)IW1; (void)ICNTL; (void)NSTEPS;
  for (int i = 0; i < 20; ++i) INFO[i] = 0;
  *MAXFRT = 1;
  Handle *h = (*N >= 1 && *LIW >= 2) ? find(get_id(IKEEP)) : NULL;
  if (!h || h->n != *N) {
    INFO[0] = -5;
    return;
  }
  put_id(IW, h->id);
  if (!h->ordered && analyse(h, A)) {
    INFO[0] = -5;
    return;
  }
  /* zero-pivot threshold, relative to the row: follows IPOPT's pivot tolerance (1e-8 by
   * default, raised when IPOPT asks for more accuracy) */
  double tol = (CNTL[0] > 0.0 ? CNTL[0] : 1e-8) * 1e-6;
  int r = factor(h, A, tol);
  if (r < 0) {
    INFO[0] = 3;
    INFO[1] = h->n - (-1 - r); /* rank */
    return;
  }
  INFO[14] = r;
}

void ma27cd_(int *N, double *A, int *LA, int *IW, int *LIW, double *W, int *MAXFRT,
             double *RHS, int *IW1, int *NSTEPS, int *ICNTL, int *INFO) {
  (void)A; (void)LA; (void)LIW; (void)W; (void)MAXFRT; (void)IW1; (void)NSTEPS; (void)ICNTL;
  for (int i = 0; i < 20; ++i) INFO[i] = 0;
  Handle *h = find(get_id(IW));
  if (!h || h->n != *N || !h->ordered) {
    INFO[0] = -5;
    return;
  }
  solve(h, RHS);
}
