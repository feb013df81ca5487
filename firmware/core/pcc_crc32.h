/* CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), bitwise so it needs no table. */
#ifndef PCC_CRC32_H
#define PCC_CRC32_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Continue a CRC: start with crc = 0; pcc_crc32("123456789", 9) == 0xCBF43926. */
uint32_t pcc_crc32_update(uint32_t crc, const void *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* PCC_CRC32_H */
