# One modality's distribution over the dictionary's categories
# (roomcat.v1.CategoryDistribution), in the dictionary's category order.
string[] categories
float64[] probabilities
string map_category   # the most probable category
bool available        # false when the modality had no data
string reason         # why there is no answer when available is false
