/* Embree 3 reference for mottle's tracing benchmark (benches/trace.rs).
 *
 * Reads the triangles and rays that `MOTTLE_TRACE_EXPORT=FILE cargo bench --bench trace` writes
 * (little endian: u32 n_vertices, u32 n_triangles, u32 n_rays; n_vertices x 3 f32;
 * n_triangles x 3 u32; n_rays x 6 f32 = origin, direction), builds an Embree scene (default
 * build quality, as mottle uses obvhs's "medium" build) and traces every ray with rtcIntersect1
 * in file order, on 1 thread and on N threads (chunks of 4096 rays handed out by an atomic
 * counter, as rayon's par_chunks does). Prints build time, trace times, Mrays/s, hit count and
 * the sum of hit distances (to compare with mottle's). Times are medians of RUNS runs; both wall
 * and process CPU time are reported because the benchmark machine is shared.
 *
 * Usage: trace_embree FILE [threads=2] [runs=5]
 */
#include <embree3/rtcore.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

#define CHUNK 4096

static double now(clockid_t clock) {
    struct timespec ts;
    clock_gettime(clock, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, n, sizeof(double), cmp_double);
    return v[n / 2];
}

static void read_exact(FILE *f, void *dst, size_t bytes, const char *what) {
    if (fread(dst, 1, bytes, f) != bytes) {
        fprintf(stderr, "short read of %s\n", what);
        exit(1);
    }
}

typedef struct {
    RTCScene scene;
    const float *rays;
    uint32_t n_rays;
    atomic_uint next_chunk;
    /* per-run results, summed by the workers */
    atomic_ulong hits;
    double sum_t; /* guarded by lock */
    pthread_mutex_t lock;
} Job;

static void *worker(void *arg) {
    Job *job = (Job *)arg;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    unsigned long hits = 0;
    double sum_t = 0.0;
    uint32_t n_chunks = (job->n_rays + CHUNK - 1) / CHUNK;
    for (;;) {
        uint32_t c = atomic_fetch_add(&job->next_chunk, 1);
        if (c >= n_chunks) break;
        uint32_t end = (c + 1) * CHUNK < job->n_rays ? (c + 1) * CHUNK : job->n_rays;
        for (uint32_t i = c * CHUNK; i < end; i++) {
            const float *r = job->rays + 6 * (size_t)i;
            struct RTCRayHit rh;
            rh.ray.org_x = r[0]; rh.ray.org_y = r[1]; rh.ray.org_z = r[2];
            rh.ray.dir_x = r[3]; rh.ray.dir_y = r[4]; rh.ray.dir_z = r[5];
            rh.ray.tnear = 0.0f;
            rh.ray.tfar = INFINITY;
            rh.ray.mask = 0xFFFFFFFF;
            rh.ray.flags = 0;
            rh.ray.time = 0.0f;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(job->scene, &ctx, &rh);
            if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
                hits++;
                sum_t += rh.ray.tfar;
            }
        }
    }
    atomic_fetch_add(&job->hits, hits);
    pthread_mutex_lock(&job->lock);
    job->sum_t += sum_t;
    pthread_mutex_unlock(&job->lock);
    return NULL;
}

static void trace(Job *job, int threads, double *wall, double *cpu) {
    atomic_store(&job->next_chunk, 0);
    atomic_store(&job->hits, 0);
    job->sum_t = 0.0;
    double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
    if (threads == 1) {
        worker(job);
    } else {
        pthread_t tid[64];
        for (int t = 0; t < threads; t++) pthread_create(&tid[t], NULL, worker, job);
        for (int t = 0; t < threads; t++) pthread_join(tid[t], NULL);
    }
    *wall = now(CLOCK_MONOTONIC) - w0;
    *cpu = now(CLOCK_PROCESS_CPUTIME_ID) - c0;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s FILE [threads=2] [runs=5]\n", argv[0]);
        return 2;
    }
    int threads = argc > 2 ? atoi(argv[2]) : 2;
    int runs = argc > 3 ? atoi(argv[3]) : 5;
    if (threads < 1 || threads > 64 || runs < 1 || runs > 100) {
        fprintf(stderr, "threads must be 1..64 and runs 1..100\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 1; }
    uint32_t hdr[3];
    read_exact(f, hdr, sizeof hdr, "header");
    uint32_t nv = hdr[0], nt = hdr[1], nr = hdr[2];
    /* Embree reads vertex buffers 16 bytes at a time: pad by one vertex. */
    float *vertices = calloc((size_t)nv * 3 + 4, sizeof(float));
    uint32_t *indices = malloc((size_t)nt * 3 * sizeof(uint32_t));
    float *rays = malloc((size_t)nr * 6 * sizeof(float));
    if (!vertices || !indices || !rays) { fprintf(stderr, "out of memory\n"); return 1; }
    read_exact(f, vertices, (size_t)nv * 12, "vertices");
    read_exact(f, indices, (size_t)nt * 12, "triangles");
    read_exact(f, rays, (size_t)nr * 24, "rays");
    fclose(f);
    printf("%u vertices, %u triangles, %u rays; Embree %s\n", nv, nt, nr, RTC_VERSION_STRING);

    for (int build_threads = 1; build_threads <= threads; build_threads += (threads > 1 ? threads - 1 : 1)) {
        char config[32];
        snprintf(config, sizeof config, "threads=%d", build_threads);
        double walls[100], cpus[100];
        RTCDevice device = NULL;
        RTCScene scene = NULL;
        for (int k = 0; k < runs; k++) {
            if (scene) rtcReleaseScene(scene);
            if (device) rtcReleaseDevice(device);
            device = rtcNewDevice(config);
            if (!device) { fprintf(stderr, "rtcNewDevice failed\n"); return 1; }
            double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
            scene = rtcNewScene(device);
            RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices, 0, 12, nv);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0, 12, nt);
            rtcCommitGeometry(geom);
            rtcAttachGeometry(scene, geom);
            rtcReleaseGeometry(geom);
            rtcCommitScene(scene);
            walls[k] = now(CLOCK_MONOTONIC) - w0;
            cpus[k] = now(CLOCK_PROCESS_CPUTIME_ID) - c0;
        }
        printf("build, %d thread(s): wall %.3f s, cpu %.3f s\n", build_threads, median(walls, runs), median(cpus, runs));
        if (build_threads == threads || threads == 1) {
            Job job = { .scene = scene, .rays = rays, .n_rays = nr };
            pthread_mutex_init(&job.lock, NULL);
            for (int t = 1; t <= threads; t += (threads > 1 ? threads - 1 : 1)) {
                for (int k = 0; k < runs; k++) trace(&job, t, &walls[k], &cpus[k]);
                double w = median(walls, runs), c = median(cpus, runs);
                printf("trace, %d thread(s): wall %.3f s = %.2f Mrays/s; cpu %.3f s = %.2f Mrays per cpu-s; %lu hits, sum t = %.3f\n",
                       t, w, nr / w / 1e6, c, nr / c / 1e6, (unsigned long)atomic_load(&job.hits), job.sum_t);
                if (threads == 1) break;
            }
        }
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
        if (threads == 1) break;
    }
    return 0;
}
