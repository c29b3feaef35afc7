"""Every format, one package per format family: its grammar, limits, rules, schema files and
scene mapping. Each grammar module ends with one `register(FormatSpec(...))`."""
