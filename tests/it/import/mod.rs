mod dirsig;
