# No metric files (summary.json is still written).
backend: ""
