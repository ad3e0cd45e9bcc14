# expect: 1:1 the deck is empty
# nothing else
