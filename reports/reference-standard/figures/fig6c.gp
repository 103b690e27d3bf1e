# Fig. 6c: inertial component mu^i = kappa beta A against I per C (SE from beta's and A's)
# re-render: cd figures && gnuplot fig6c.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig6c.png'
set title "Fig. 6c:\ninertial component mu^i = kappa beta A against I per C (SE from beta's\nand A's) (K = 0.001)" noenhanced
set xlabel 'I' noenhanced
set ylabel 'mu^i' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig6c.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     'fig6c.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     'fig6c.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     'fig6c.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     'fig6c.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     'fig6c.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10'
