# The smallest valid configuration: every key at its default (SPEC.md section 1).
{}
