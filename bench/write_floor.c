/* The floor under any writer of N bytes to a file: the time to put N bytes of ready text into
 * a new file by the fastest system interfaces, with the same atomic output as mottle (a
 * temporary name in the same folder, fsync, rename onto the final name, replacing an old file).
 * Nothing is computed: the bytes are a fixed pattern prepared before the clock starts.
 *
 * usage: write_floor OUT BYTES MODE   prints "MODE seconds": the clock starts before the temporary
 *                                      file is created and stops after the rename
 * modes: write:SIZE      write() from one thread in blocks of SIZE (1M, 4M, 16M, 64M …)
 *        fwrite:SIZE     fallocate the whole size first, then write() in blocks of SIZE
 *        mmap:T          ftruncate, a shared mapping, T threads (1 or 2) each on its own half:
 *                        MADV_POPULATE_WRITE a 512 KiB window, copy the bytes into it, next window
 *        populate:T      only the MADV_POPULATE_WRITE part of mmap:T (pages made, nothing copied)
 *
 * build: cc -O2 -pthread -o write_floor bench/write_floor.c       (Linux ≥ 5.14 for the mmap modes)
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23
#endif

static const size_t WINDOW = 512 << 10;

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void die(const char *what) {
    perror(what);
    exit(1);
}

static size_t parse_size(const char *s) {
    char *end;
    size_t v = strtoull(s, &end, 10);
    if (*end == 'K' || *end == 'k') v <<= 10;
    if (*end == 'M' || *end == 'm') v <<= 20;
    if (*end == 'G' || *end == 'g') v <<= 30;
    return v;
}

/* The source bytes: `.ems`-like rows, longer than the largest block. */
static char *pattern;
static size_t pattern_len;

struct half {
    char *map;
    size_t from, to;
    int copy;
};

static void *fill_half(void *arg) {
    struct half *h = arg;
    for (size_t at = h->from; at < h->to; at += WINDOW) {
        size_t n = h->to - at < WINDOW ? h->to - at : WINDOW;
        /* Populate whole pages: the window starts on a page (WINDOW and the halves are
         * page-aligned but for the last window). */
        size_t page = at & ~(size_t)4095;
        if (madvise(h->map + page, at + n - page, MADV_POPULATE_WRITE) != 0) die("madvise");
        if (h->copy) memcpy(h->map + at, pattern + (at % (pattern_len / 2)), n);
    }
    return NULL;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s OUT BYTES MODE\n", argv[0]);
        return 2;
    }
    const char *out = argv[1];
    size_t bytes = parse_size(argv[2]);
    const char *mode = argv[3];
    size_t block = 64 << 20;
    const char *colon = strchr(mode, ':');
    size_t arg = colon ? parse_size(colon + 1) : 0;
    if (strncmp(mode, "write:", 6) == 0 || strncmp(mode, "fwrite:", 7) == 0) block = arg;
    if (block == 0) block = 1 << 20;

    pattern_len = 2 * (block > WINDOW ? block : WINDOW);
    pattern = malloc(pattern_len);
    const char row[] = "1.2345\t0.9876543\n";
    size_t filled = sizeof row - 1;
    memcpy(pattern, row, filled);
    while (filled < pattern_len) {
        size_t n = filled < pattern_len - filled ? filled : pattern_len - filled;
        memcpy(pattern + filled, pattern, n);
        filled += n;
    }

    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.floor-tmp-%d", out, (int)getpid());
    double t0 = now();
    int fd = open(tmp, O_RDWR | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) die("open");
    if (strncmp(mode, "write:", 6) == 0 || strncmp(mode, "fwrite:", 7) == 0) {
        if (mode[0] == 'f' && fallocate(fd, 0, 0, bytes) != 0) die("fallocate");
        for (size_t at = 0; at < bytes;) {
            size_t n = bytes - at < block ? bytes - at : block;
            ssize_t w = write(fd, pattern + (at % block), n);
            if (w <= 0) die("write");
            at += w;
        }
    } else if (strncmp(mode, "mmap:", 5) == 0 || strncmp(mode, "populate:", 9) == 0) {
        int threads = arg == 2 ? 2 : 1;
        if (ftruncate(fd, bytes) != 0) die("ftruncate");
        char *map = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
        if (map == MAP_FAILED) die("mmap");
        size_t mid = threads == 2 ? (bytes / 2) & ~(WINDOW - 1) : bytes;
        struct half a = {map, 0, mid, mode[0] == 'm'}, b = {map, mid, bytes, mode[0] == 'm'};
        pthread_t t;
        if (threads == 2 && pthread_create(&t, NULL, fill_half, &b) != 0) die("pthread_create");
        fill_half(&a);
        if (threads == 2) pthread_join(t, NULL);
        if (munmap(map, bytes) != 0) die("munmap");
    } else {
        fprintf(stderr, "unknown mode %s\n", mode);
        return 2;
    }
    if (fsync(fd) != 0) die("fsync");
    if (close(fd) != 0) die("close");
    if (rename(tmp, out) != 0) die("rename");
    printf("%s %.4f\n", mode, now() - t0);
    return 0;
}
