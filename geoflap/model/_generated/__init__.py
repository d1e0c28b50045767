"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: geoflap/model/derive/*.py, sha256 9072ae2496c5d721141348f47b98e6822c981cee8b6f6efeff5a275ebfb9acfe
"""

SOURCE_SHA256 = '9072ae2496c5d721141348f47b98e6822c981cee8b6f6efeff5a275ebfb9acfe'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
