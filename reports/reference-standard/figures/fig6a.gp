# Fig. 6a: measured mu against mu^s + mu^i = beta (F0(C) + kappa A), per C
# re-render: cd figures && gnuplot fig6a.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig6a.png'
set title "Fig. 6a:\nmeasured mu against mu^s + mu^i = beta (F0(C) + kappa A), per C (K = 0.001)" noenhanced
set xlabel 'mu^s + mu^i' noenhanced
set ylabel 'mu' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig6a.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     'fig6a.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     'fig6a.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     'fig6a.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     'fig6a.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     'fig6a.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10', \
     x with lines lc 'black' title 'mu = mu^s + mu^i'
