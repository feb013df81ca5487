/* Key files (docs/security.md): one key per file, one line "KIND HEX" (lines starting with '#'
 * are comments), KIND one of
 *   pcc-hmac-sha256      32-byte shared key of the authenticated messages (pcc_msg_auth.h)
 *   pcc-ed25519-secret   32-byte Ed25519 seed of a plan signer (pcc-plan --sign)
 *   pcc-ed25519-public   32-byte Ed25519 public key a runtime trusts (pcc-rt --trust-key)
 * A secret key file must be a regular file that neither group nor others may read or write
 * (mode 0600 or stricter); a public key file must not be writable by group or others. Reading
 * refuses anything else with one line in why. */
#ifndef PCC_KEY_FILE_H
#define PCC_KEY_FILE_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum { PCC_KEY_LEN = 32, PCC_KEY_WHY_LEN = 256 };

typedef enum { PCC_KEY_HMAC = 0, PCC_KEY_SIGN_SECRET = 1, PCC_KEY_SIGN_PUBLIC = 2 } pcc_key_kind_t;

typedef enum {
  PCC_KEY_OK = 0,
  PCC_KEY_ERR_ARG = -1,
  PCC_KEY_ERR_IO = -2,          /* cannot open, read or write */
  PCC_KEY_ERR_PERMISSIONS = -3, /* not a regular file, or open to group or others */
  PCC_KEY_ERR_FORMAT = -4       /* not one line "KIND HEX" of the expected kind and length */
} pcc_key_err_t;

/* The KIND word of a kind. */
const char *pcc_key_kind_name(int kind);

/* Reads the key of the given kind into key[PCC_KEY_LEN]. why (cap bytes) gets one line on error. */
int pcc_key_file_read(const char *path, int kind, uint8_t key[PCC_KEY_LEN], char *why, int cap);

/* Writes a new key file (refuses to overwrite one): mode 0600 for secrets, 0644 for public keys. */
int pcc_key_file_write(const char *path, int kind, const uint8_t key[PCC_KEY_LEN], char *why, int cap);

#ifdef __cplusplus
}
#endif

#endif /* PCC_KEY_FILE_H */
