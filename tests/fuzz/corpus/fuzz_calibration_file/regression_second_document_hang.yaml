%YAML:1.0
---ÞÞÞrmat: .1
-€--ÞÞÞr0
---ÞÞÞrmat: .1
-€--ÞÞÞmat: l%d