/* The memory limits of a process (sysmem.h, issue 15), on trees of files made here that stand
 * for /proc and the cgroup file systems, and on this process itself:
 * - MemAvailable alone; a cgroup v2 limit (a Slurm job's --mem) two levels up, tighter than
 *   MemAvailable: its room is the limit minus what the group uses, its inactive page cache not
 *   counted as used, and a level without a limit ("max") is passed over;
 *   a cgroup v1 hierarchy whose own group has no limit (the page-counter maximum) but whose
 *   parent has one, and a mount that shows a group's subtree (a container's mount root);
 * - RLIMIT_AS and RLIMIT_DATA: the limit minus what the process maps (VmSize, VmData), the
 *   tighter of the two named; none: not known (0);
 * - this process: a budget from the real files; in a child with setrlimit(RLIMIT_AS), the
 *   address space left is the limit minus what it maps, within what it maps meanwhile. */
#include "testutil.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/sysmem.h"

static char root[4096];

/* Write text to root/rel, making the folders on the way. */
static void put(const char *rel, const char *text)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    for (char *p = path + strlen(root) + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            mkdir(path, 0755);
            *p = '/';
        }
    FILE *f = fopen(path, "w");
    if (!f)
        fail_msg("cannot write %s", path);
    fputs(text, f);
    fclose(f);
}

static const char *at(const char *rel)
{
    static char slots[4][8192];
    static int next;
    char *p = slots[next++ % 4];
    snprintf(p, 8192, "%s/%s", root, rel);
    return p;
}

static eilc_sysmem_sources sources(void)
{
    return (eilc_sysmem_sources){.meminfo = at("proc/meminfo"),
                                 .status = at("proc/status"),
                                 .cgroup = at("proc/cgroup"),
                                 .mountinfo = at("proc/mountinfo"),
                                 .fixed_rlimits = true,
                                 .as_limit = SIZE_MAX,
                                 .data_limit = SIZE_MAX};
}

static int setup(void **state)
{
    (void)state;
    snprintf(root, sizeof root, "%s", tu_temp_dir());
    put("proc/meminfo", "MemTotal:       24000000 kB\nMemFree:  1 kB\nMemAvailable:     500000 kB\n");
    put("proc/status", "Name:\teilc\nVmPeak:\t  200000 kB\nVmSize:\t  100000 kB\nVmData:\t   50000 kB\n");
    put("proc/cgroup", "");
    put("proc/mountinfo", "");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char out[256];
    tu_run(out, sizeof out, "rm -rf '%s'", root);
    return 0;
}

static void test_memavailable_alone(void **state)
{
    (void)state;
    eilc_sysmem_sources s = sources();
    eilc_memory_budget b;
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, (size_t)500000 * 1024);
    assert_string_equal(b.memory_from, "available memory (MemAvailable)");
    assert_int_equal(b.address_space, 0); /* no limit */
    /* nothing readable: nothing known, nothing refused */
    s.meminfo = at("proc/none");
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, 0);
}

static void test_cgroup_v2(void **state)
{
    (void)state;
    char line[8400];
    snprintf(line, sizeof line,
             "22 1 8:1 / / rw - ext4 /dev/sda1 rw\n"
             "30 22 0:26 / %s/cg2 rw,nosuid - cgroup2 cgroup2 rw,nsdelegate\n",
             root);
    put("proc/mountinfo", line);
    put("proc/cgroup", "0::/slurm/job_7/step_0\n");
    put("cg2/memory.stat", "anon 0\n"); /* the root: no memory.max */
    put("cg2/slurm/memory.max", "max\n");
    put("cg2/slurm/memory.current", "900000000\n");
    put("cg2/slurm/job_7/memory.max", "300000000\n");
    put("cg2/slurm/job_7/memory.current", "100000000\n");
    put("cg2/slurm/job_7/memory.stat", "anon 70000000\nfile 30000000\ninactive_file 20000000\n");
    put("cg2/slurm/job_7/step_0/memory.max", "max\n");
    put("cg2/slurm/job_7/step_0/memory.current", "90000000\n");
    eilc_sysmem_sources s = sources();
    eilc_memory_budget b;
    eilc_sysmem_budget(&b, &s);
    /* 300e6 - (100e6 - 20e6): the job's limit, tighter than MemAvailable (512e6) */
    assert_int_equal(b.memory, 220000000);
    char want[8400];
    snprintf(want, sizeof want,
             "the memory cgroup limit %s/cg2/slurm/job_7/memory.max (300000000 bytes, 80000000 in "
             "use)",
             root);
    assert_string_equal(b.memory_from, want);
    /* a step limit tighter still wins; a limit looser than MemAvailable does not */
    put("cg2/slurm/job_7/step_0/memory.max", "150000000\n");
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, 60000000);
    put("cg2/slurm/job_7/step_0/memory.max", "max\n");
    put("cg2/slurm/job_7/memory.max", "9000000000\n");
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, (size_t)500000 * 1024);
    /* a group over its limit has no room: refused, not unknown */
    put("cg2/slurm/job_7/memory.max", "50000000\n");
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, 1);
}

static void test_cgroup_v1(void **state)
{
    (void)state;
    char line[16384];
    snprintf(line, sizeof line,
             "33 32 0:30 / %s/cpu rw,relatime - cgroup cgroup rw,cpu\n"
             "36 32 0:33 / %s/memory rw,relatime - cgroup cgroup rw,memory\n"
             "42 32 0:39 / %s/unified rw,relatime - cgroup2 cgroup2 rw\n",
             root, root, root);
    put("proc/mountinfo", line);
    put("proc/cgroup", "8:pids:/\n4:memory:/docker/abc\n1:cpu:/\n0::/\n");
    /* its own group: the page counter's maximum, no limit; the parent's: 200e6 */
    put("memory/docker/abc/memory.limit_in_bytes", "9223372036854771712\n");
    put("memory/docker/abc/memory.usage_in_bytes", "10000000\n");
    put("memory/docker/memory.limit_in_bytes", "200000000\n");
    put("memory/docker/memory.usage_in_bytes", "150000000\n");
    put("memory/docker/memory.stat", "cache 60000000\ninactive_file 1\ntotal_inactive_file 50000000\n");
    put("memory/memory.limit_in_bytes", "9223372036854771712\n");
    put("memory/memory.usage_in_bytes", "9000000000\n");
    eilc_sysmem_sources s = sources();
    eilc_memory_budget b;
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, 100000000); /* 200e6 - (150e6 - 50e6) */
    assert_non_null(strstr(b.memory_from, "/memory/docker/memory.limit_in_bytes"));
    /* a container's mount shows its own group as the root of the hierarchy */
    snprintf(line, sizeof line, "36 32 0:33 /docker/abc %s/inner rw - cgroup cgroup rw,memory\n",
             root);
    put("proc/mountinfo", line);
    put("proc/cgroup", "4:memory:/docker/abc/sub\n");
    put("inner/sub/memory.limit_in_bytes", "64000000\n");
    put("inner/sub/memory.usage_in_bytes", "4000000\n");
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.memory, 60000000);
    assert_non_null(strstr(b.memory_from, "/inner/sub/memory.limit_in_bytes"));
}

static void test_address_space_limits(void **state)
{
    (void)state;
    eilc_sysmem_sources s = sources();
    eilc_memory_budget b;
    s.as_limit = (size_t)400000 * 1024;
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.address_space, (size_t)300000 * 1024); /* the limit minus VmSize */
    char want[256];
    snprintf(want, sizeof want, "the address-space limit (ulimit -v) (%zu bytes, %d mapped)",
             s.as_limit, 100000 * 1024);
    assert_string_equal(b.address_from, want);
    /* RLIMIT_DATA counts VmData: the tighter of the two */
    s.data_limit = (size_t)100000 * 1024;
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.address_space, (size_t)50000 * 1024);
    assert_non_null(strstr(b.address_from, "ulimit -d"));
    /* a limit below what is mapped: no room */
    s.data_limit = SIZE_MAX;
    s.as_limit = 1000;
    eilc_sysmem_budget(&b, &s);
    assert_int_equal(b.address_space, 1);
}

/* The budget of this process, from its real files; and of a child under setrlimit(RLIMIT_AS). */
static void test_this_process(void **state)
{
    (void)state;
    eilc_memory_budget b;
    eilc_sysmem_budget(&b, NULL);
    assert_true(b.memory > 0); /* MemAvailable, at least */
    assert_true(b.memory_from[0] != '\0');
    struct rlimit r;
    assert_int_equal(getrlimit(RLIMIT_AS, &r), 0);
    if (r.rlim_cur == RLIM_INFINITY)
        assert_int_equal(b.address_space, 0);
#if defined(__SANITIZE_ADDRESS__)
    return; /* AddressSanitizer's shadow memory maps more than any such limit */
#endif

    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        const size_t limit = (size_t)4 << 30;
        struct rlimit lim = {limit, limit};
        eilc_memory_budget c;
        size_t got[2] = {0, 0};
        if (setrlimit(RLIMIT_AS, &lim) == 0) {
            eilc_sysmem_budget(&c, NULL);
            got[0] = c.address_space;
            got[1] = strstr(c.address_from, "ulimit -v") != NULL;
        }
        ssize_t w = write(fd[1], got, sizeof got);
        _exit(w == (ssize_t)sizeof got ? 0 : 1);
    }
    close(fd[1]);
    size_t got[2] = {0, 0};
    assert_int_equal(read(fd[0], got, sizeof got), (ssize_t)sizeof got);
    close(fd[0]);
    int st;
    waitpid(pid, &st, 0);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    /* 4 GiB minus what this test maps: between 3 and 4 GiB */
    assert_true(got[0] > ((size_t)3 << 30) && got[0] < ((size_t)4 << 30));
    assert_true(got[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_memavailable_alone, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cgroup_v2, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cgroup_v1, setup, teardown),
        cmocka_unit_test_setup_teardown(test_address_space_limits, setup, teardown),
        cmocka_unit_test(test_this_process),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
