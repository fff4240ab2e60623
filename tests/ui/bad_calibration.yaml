bad: [yaml
