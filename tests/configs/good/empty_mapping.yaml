# The smallest valid configuration: every key at its default (docs/definition.md section 1).
{}
