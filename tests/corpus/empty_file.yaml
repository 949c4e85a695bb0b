# expect: YAML mapping
# nothing here
