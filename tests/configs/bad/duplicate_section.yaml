# expect: duplicate_section.yaml:4:1: | plant: duplicate key | first defined at line 2, column 1
plant: {Jm: 1}
ilc: {Wu: 1}
plant: {Ja: 1}
