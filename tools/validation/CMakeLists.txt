# Validation programs (docs/validation.md).
