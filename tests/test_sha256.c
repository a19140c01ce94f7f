/* SHA-256 (base/sha256.c), the digest an effective file records of its results CSV:
 * - the test vectors of FIPS 180-4's examples ("abc", the 448-bit message, the empty message,
 *   one million 'a');
 * - the same digest fed in pieces of every size 1..130 (the block boundaries: 55, 56, 63, 64
 *   bytes are where the padding changes);
 * - files of 0 to 3 blocks and random bytes against `sha256sum` (coreutils, not eilc's code),
 *   with their sizes; a directory is refused (EINVAL). */
#include "testutil.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/sha256.h"

static void hex_of(const void *p, size_t n, char hex[EILC_SHA256_HEX])
{
    eilc_sha256 s;
    unsigned char d[32];
    eilc_sha256_init(&s);
    eilc_sha256_update(&s, p, n);
    eilc_sha256_final(&s, d);
    eilc_sha256_hex(d, hex);
}

static void test_fips_vectors(void **state)
{
    (void)state;
    char hex[EILC_SHA256_HEX];
    hex_of("abc", 3, hex);
    assert_string_equal(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    hex_of("", 0, hex);
    assert_string_equal(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    const char *m448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    hex_of(m448, strlen(m448), hex);
    assert_string_equal(hex, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    char *a = malloc(1000000);
    assert_non_null(a);
    memset(a, 'a', 1000000);
    hex_of(a, 1000000, hex);
    assert_string_equal(hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    free(a);
}

/* Fed in pieces of k bytes, the digest of the whole. */
static void test_pieces(void **state)
{
    (void)state;
    unsigned char msg[300];
    uint64_t rng = 7;
    for (size_t i = 0; i < sizeof msg; i++)
        msg[i] = (unsigned char)(256.0 * (0.5 + 0.5 * tu_uniform(&rng)));
    for (size_t n = 0; n <= sizeof msg; n += 1 + n / 8) {
        char whole[EILC_SHA256_HEX];
        hex_of(msg, n, whole);
        for (size_t k = 1; k <= 130; k++) {
            eilc_sha256 s;
            unsigned char d[32];
            char hex[EILC_SHA256_HEX];
            eilc_sha256_init(&s);
            for (size_t i = 0; i < n; i += k)
                eilc_sha256_update(&s, msg + i, n - i < k ? n - i : k);
            eilc_sha256_final(&s, d);
            eilc_sha256_hex(d, hex);
            if (strcmp(hex, whole) != 0)
                fail_msg("%zu bytes in pieces of %zu: %s, whole %s", n, k, hex, whole);
        }
    }
}

/* Files against sha256sum. */
static void test_files_against_sha256sum(void **state)
{
    (void)state;
    const char *dir = tu_temp_dir();
    static const size_t sizes[] = {0, 1, 55, 56, 63, 64, 65, 119, 120, 128, 191, 100000, 200003};
    uint64_t rng = 11;
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        char path[4200], want[256], hex[EILC_SHA256_HEX];
        snprintf(path, sizeof path, "%s/f%zu.bin", dir, i);
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        for (size_t j = 0; j < sizes[i]; j++)
            fputc((int)(256.0 * (0.5 + 0.5 * tu_uniform(&rng))) & 255, f);
        assert_int_equal(fclose(f), 0);
        assert_int_equal(tu_run(want, sizeof want, "sha256sum < '%s' | cut -d' ' -f1", path), 0);
        want[strcspn(want, "\n")] = '\0';
        long long bytes = -1;
        assert_int_equal(eilc_sha256_file(path, hex, &bytes), 0);
        assert_string_equal(hex, want);
        assert_int_equal(bytes, (long long)sizes[i]);
    }
    char hex[EILC_SHA256_HEX];
    long long bytes;
    assert_int_equal(eilc_sha256_file(dir, hex, &bytes), EINVAL);
    char missing[4200];
    snprintf(missing, sizeof missing, "%s/none", dir);
    assert_int_equal(eilc_sha256_file(missing, hex, &bytes), ENOENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fips_vectors),
        cmocka_unit_test(test_pieces),
        cmocka_unit_test(test_files_against_sha256sum),
    };
    return cmocka_run_group_tests_name("sha256", tests, NULL, NULL);
}
