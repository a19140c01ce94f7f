/**
 * @file sha256.h
 * @brief SHA-256 (FIPS 180-4): the digest of a file's bytes, as `sha256sum` and Python's
 *        hashlib compute it. An effective file records the digest of its results CSV
 *        (docs/usage.md "Output"), so that a CSV edited, cut or replaced after its run is told
 *        from the one its effective file describes.
 */
#ifndef EILC_SHA256_H
#define EILC_SHA256_H

#include <stddef.h>
#include <stdint.h>

/** The running state of one digest. Start it with eilc_sha256_init. */
typedef struct {
    uint32_t h[8];         ///< the chaining value H(i)
    unsigned char buf[64]; ///< the message block being filled
    size_t nbuf;           ///< bytes in buf
    uint64_t bytes;        ///< message length so far [bytes]
} eilc_sha256;

/** The digest's text: 64 lowercase hex digits and a NUL. */
#define EILC_SHA256_HEX 65

void eilc_sha256_init(eilc_sha256 *s);
/** Feed n bytes of p (n may be 0). */
void eilc_sha256_update(eilc_sha256 *s, const void *p, size_t n);
/** The 32-byte digest of everything fed; s must be started again to be reused. */
void eilc_sha256_final(eilc_sha256 *s, unsigned char out[32]);
/** The digest as 64 lowercase hex digits into hex (EILC_SHA256_HEX bytes). */
void eilc_sha256_hex(const unsigned char digest[32], char hex[EILC_SHA256_HEX]);

/** The digest (hex) and the size of the file at path, read to its end through a regular-file
 *  check (input.h). Returns 0, or the errno of the open or read that failed (EISDIR, ... for a
 *  file that is not regular: EINVAL). */
int eilc_sha256_file(const char *path, char hex[EILC_SHA256_HEX], long long *bytes);

#endif
